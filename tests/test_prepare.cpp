// tempo-prepare's library: trimming, downsampling at phase offsets, the 20 ms pairing, the split by
// demonstration and the normalisation, on synthetic recordings whose values say where they came from.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "data/dataset.h"
#include "data/hdf5.h"
#include "prepare/prepare.h"
#include "synthetic_recording.h"

namespace tempo {
namespace {

using testing_data::SyntheticDemo;
using testing_data::SyntheticRecording;

TEST(Prepare, TrimsToTheMotionWithItsLeadAndTail) {
  prepare::PrepareConfig c;
  c.phase_offsets = 1;
  const data::Dataset d = prepare::Prepare(SyntheticRecording(2), c, "synthetic.h5");
  ASSERT_EQ(d.sequences.size(), 6u);
  for (const data::Sequence& s : d.sequences) {
    // The minimum-jerk move of 0.2 rad over [0.5, 2.5] s leaves its start by 3 mrad (1.5 %, 10 tau^3 = 0.015)
    // at 0.5 + 2 x 0.1145 = 0.729 s and comes within 3 mrad of its end at 2.271 s; the sequence starts
    // lead_s = 0.2 s before and ends tail_s = 1.0 s after, to within one 20 ms model step.
    const double start_s = static_cast<double>(s.start_tick) / 1000.0;
    EXPECT_NEAR(start_s, 0.729 - 0.2, 0.02);
    const double end_s = start_s + static_cast<double>(s.length() - 1) * 0.02;
    EXPECT_NEAR(end_s, 2.271 + 1.0, 0.03);
  }
}

TEST(Prepare, TargetsAreThePrimaryOneLookaheadLaterAtEveryPhase) {
  prepare::PrepareConfig c;  // 50 Hz, 20 phases, 1 step look-ahead = 20 ms = 20 ticks
  const data::Dataset d = prepare::Prepare(SyntheticRecording(2), c, "synthetic.h5");
  std::set<int64_t> phases;
  for (const data::Sequence& s : d.sequences) {
    phases.insert(s.phase_ticks);
    for (Eigen::Index k = 0; k < s.length(); ++k) {
      const double input_tick = static_cast<double>(s.start_tick + 20 * k);
      // The primary's dq2 is its sample index: the target comes 20 ticks after the input.
      ASSERT_EQ(s.targets(k, 4), input_tick + 20.0) << s.demo << " step " << k;
      ASSERT_DOUBLE_EQ(s.inputs(k, 1), 0.1);
    }
  }
  EXPECT_EQ(phases.size(), 20u);
  EXPECT_EQ(*phases.rbegin(), 19);
  EXPECT_EQ(d.rates.lookahead_ticks(), 20);
  EXPECT_EQ(d.input_names.front(), "replica/q_rad/1");
  EXPECT_EQ(d.target_names.back(), "primary/tau_res_Nm/3");
}

// A rate scaled with the command: a letter of T s is sampled every 20 T / rate_reference_s ticks (at the
// nearest tick), the target one such step later; a step shorter than the phase count keeps each phase once.
TEST(Prepare, AScaledRateStepsEachLetterInProportionToItsCommand) {
  prepare::PrepareConfig c;
  c.rate_reference_s = 6.0;  // A at 3 s: 10 ticks a step; B at 4 s: 13.33; C at 2 s: 6.67
  const data::Dataset d = prepare::Prepare(SyntheticRecording(2), c, "synthetic.h5");
  EXPECT_EQ(d.rates.rate_reference_s, 6.0);
  std::map<double, std::set<int64_t>> phases;
  for (const data::Sequence& s : d.sequences) {
    const double step = 20.0 * s.time_command_s / 6.0;
    phases[s.time_command_s].insert(s.phase_ticks);
    for (Eigen::Index k = 0; k < s.length(); ++k) {
      const auto input_tick = static_cast<double>(s.start_tick + std::llround(static_cast<double>(k) * step));
      ASSERT_EQ(s.targets(k, 4), input_tick + static_cast<double>(std::llround(step))) << s.demo << " step " << k;
    }
  }
  EXPECT_EQ(phases[3.0].size(), 10u);  // phases floor(p x 10 / 20): 0 to 9
  EXPECT_EQ(phases[2.0].size(), 7u);   // floor(p x 6.67 / 20): 0 to 6
  EXPECT_EQ(phases[4.0].size(), 13u);  // floor(p x 13.33 / 20): 0 to 12
  // The fixed rate keeps all 20 phases of every demonstration.
  const data::Dataset fixed = prepare::Prepare(SyntheticRecording(2), prepare::PrepareConfig{}, "synthetic.h5");
  EXPECT_EQ(fixed.rates.rate_reference_s, 0.0);
  EXPECT_EQ(fixed.sequences.size(), 6u * 20u);
}

TEST(Prepare, RecordingsAtAnotherMultipleRateAreDownsampledToTheSameModelRate) {
  prepare::PrepareConfig c;
  c.phase_offsets = 10;
  const data::Dataset d = prepare::Prepare(SyntheticRecording(2, 500), c, "synthetic500.h5");
  EXPECT_EQ(d.rates.ticks_per_step(), 10);
  const data::Sequence& s = d.sequences.front();
  EXPECT_EQ(s.targets(1, 4) - s.targets(0, 4), 10.0);  // 10 samples of 2 ms = 20 ms per model step
  EXPECT_EQ(s.targets(0, 4) - static_cast<double>(s.start_tick), 10.0);
}

TEST(Prepare, RefusesRatesThatDoNotFit) {
  prepare::PrepareConfig c;
  try {
    prepare::Prepare(SyntheticRecording(2, 500), c, "slow.h5");
    FAIL() << "20 phase offsets from a 500 Hz recording were accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "slow.h5: /rate_hz: 20 phase offsets need a recording of at least 1000 Hz"),
              std::string::npos)
        << e.what();
  }
  c.phase_offsets = 1;
  try {
    prepare::Prepare(SyntheticRecording(2, 1030), c, "odd.h5");
    FAIL() << "a 1030 Hz recording was accepted for a 50 Hz model";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("not a multiple of model_hz 50"), std::string::npos) << e.what();
  }
}

TEST(Prepare, SplitsByDemonstrationWithEveryConditionInBothSplits) {
  prepare::PrepareConfig c;
  c.phase_offsets = 4;
  const data::Dataset d = prepare::Prepare(SyntheticRecording(10), c, "synthetic.h5");
  std::map<int64_t, bool> split_of_demo;
  std::map<std::pair<int, bool>, int> demos_per_task_and_split;
  for (const data::Sequence& s : d.sequences) {
    const auto [it, inserted] = split_of_demo.emplace(s.demo_index, s.validation);
    EXPECT_EQ(it->second, s.validation) << "phases of " << s.demo << " fell into both splits";
    if (inserted) ++demos_per_task_and_split[{s.task_index, s.validation}];
  }
  for (int task = 0; task < 3; ++task) {
    EXPECT_EQ((demos_per_task_and_split[{task, true}]), 2);  // 20 % of 10
    EXPECT_EQ((demos_per_task_and_split[{task, false}]), 8);
  }
  // Another seed, another split; the same seed, the same one.
  c.seed = 2;
  const data::Dataset other = prepare::Prepare(SyntheticRecording(10), c, "synthetic.h5");
  c.seed = 1;
  const data::Dataset same = prepare::Prepare(SyntheticRecording(10), c, "synthetic.h5");
  bool differs = false;
  for (size_t i = 0; i < d.sequences.size(); ++i) {
    differs |= other.sequences[i].validation != d.sequences[i].validation;
    EXPECT_EQ(same.sequences[i].validation, d.sequences[i].validation);
  }
  EXPECT_TRUE(differs);
}

TEST(Prepare, NormalisationComesFromTheTrainingSplitOnly) {
  prepare::PrepareConfig c;
  c.phase_offsets = 1;
  data::Recording rec = SyntheticRecording(2);
  const data::Dataset first = prepare::Prepare(rec, c, "synthetic.h5");
  // Make the validation demonstrations move much further: the statistics must not change.
  for (const data::Sequence& s : first.sequences)
    if (s.validation)
      rec.demos[static_cast<size_t>(s.demo_index)] =
          SyntheticDemo(rec.demos[static_cast<size_t>(s.demo_index)].task,
                        rec.demos[static_cast<size_t>(s.demo_index)].commanded_time_s, 1000, 0.9);
  const data::Dataset second = prepare::Prepare(rec, c, "synthetic.h5");
  EXPECT_EQ(first.normalisation.input_max, second.normalisation.input_max);
  EXPECT_EQ(first.normalisation.target_min, second.normalisation.target_min);
  EXPECT_NEAR(second.normalisation.input_max[0], 0.2 + 0.01, 1e-3);
  EXPECT_EQ(second.normalisation.time_min_s, 2.0);
  EXPECT_EQ(second.normalisation.time_max_s, 4.0);
  // Min-max maps the training range onto [0, 1]; constant features map to the middle.
  EXPECT_DOUBLE_EQ(second.normalisation.Input(0, second.normalisation.input_max[0]), 1.0);
  EXPECT_DOUBLE_EQ(second.normalisation.Input(1, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(second.normalisation.Time(3.0), 0.5);
  EXPECT_DOUBLE_EQ(second.normalisation.TargetUnits(0, second.normalisation.Target(0, 0.05)), 0.05);
}

TEST(Prepare, RefusesAConditionWithOneDemonstrationAndUnknownTasks) {
  prepare::PrepareConfig c;
  c.phase_offsets = 1;
  EXPECT_THROW(prepare::Prepare(SyntheticRecording(1), c, "one.h5"), DataError);
  c.tasks = {"A", "B"};
  try {
    prepare::Prepare(SyntheticRecording(2), c, "abc.h5");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(
        std::string(e.what()).find("abc.h5: /data/demo_4/task: task 'C' is not one of the config's tasks"),
        std::string::npos)
        << e.what();
  }
}

// A recording from another writer need not number its groups demo_0, demo_1, ...: errors and the
// sequences' provenance name the group the demonstration was read from, not its position.
TEST(Prepare, NamesDemonstrationsByTheirGroupInTheRecording) {
  const std::string path = ::testing::TempDir() + "tempo_prepare_groups.h5";
  data::WriteRecording(path, SyntheticRecording(2));
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Lmove(f, "/data/demo_4", f, "/data/take_C1", H5P_DEFAULT, H5P_DEFAULT), 0);
    ASSERT_GE(H5Lmove(f, "/data/demo_5", f, "/data/take_C2", H5P_DEFAULT, H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  const data::Recording rec = data::ReadRecording(path);
  prepare::PrepareConfig c;
  c.phase_offsets = 1;
  std::set<std::string> demos;
  for (const data::Sequence& s : prepare::Prepare(rec, c, path).sequences) demos.insert(s.demo);
  EXPECT_EQ(demos.count("take_C1"), 1u);
  EXPECT_EQ(demos.count("take_C2"), 1u);
  EXPECT_EQ(demos.count("demo_4") + demos.count("demo_5"), 0u);
  c.tasks = {"A", "B"};
  try {
    prepare::Prepare(rec, c, path);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("/data/take_C1/task: task 'C'"), std::string::npos) << e.what();
  }
}

// Real logs come one condition per import (one --task and --time): several recordings make one dataset,
// with every condition, the time command's range over all of them, and each sequence named by its file.
TEST(Prepare, CombinesSeveralRecordingsIntoOneDataset) {
  prepare::PrepareConfig c;
  c.phase_offsets = 1;
  data::Recording slow, fast;
  for (int k = 0; k < 2; ++k) {
    slow.demos.push_back(testing_data::SyntheticDemo("A", 6.0, 1000, 0.2 + 0.01 * k));
    fast.demos.push_back(testing_data::SyntheticDemo("A", 3.0, 1000, 0.2 + 0.01 * k));
  }
  fast.demos.push_back(testing_data::SyntheticDemo("A", 9.0, 1000));  // with one in the other file
  slow.demos.push_back(testing_data::SyntheticDemo("A", 9.0, 1000));
  const data::Dataset d = prepare::Prepare({{&slow, "a6.h5"}, {&fast, "a3.h5"}}, c);
  ASSERT_EQ(d.sequences.size(), 6u);
  EXPECT_EQ(d.sequences[0].demo, "a6.h5:demo_0");
  EXPECT_EQ(d.sequences[3].demo, "a3.h5:demo_0");
  EXPECT_EQ(d.sequences[3].time_command_s, 3.0);
  EXPECT_EQ(d.normalisation.time_min_s, 3.0);
  EXPECT_EQ(d.normalisation.time_max_s, 9.0);
  // Each condition has one demonstration in validation, the rest in training.
  std::map<double, int> validation;
  for (const auto& s : d.sequences) validation[s.time_command_s] += s.validation;
  EXPECT_EQ(validation, (std::map<double, int>{{3.0, 1}, {6.0, 1}, {9.0, 1}}));
  // One recording alone keeps its groups' names.
  const data::Recording one = SyntheticRecording(2);
  EXPECT_EQ(prepare::Prepare({{&one, "one.h5"}}, c).sequences[0].demo, "demo_0");
}

TEST(Prepare, RefusesRecordingsOfDifferentRatesNamingTheOddOne) {
  prepare::PrepareConfig c;
  const data::Recording at1000 = SyntheticRecording(2), at500 = SyntheticRecording(2, 500);
  try {
    prepare::Prepare({{&at1000, "a.h5"}, {&at500, "b.h5"}}, c);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("b.h5: /rate_hz: recorded at 500 Hz, but a.h5 at 1000 Hz"),
              std::string::npos)
        << e.what();
  }
  // A demonstration's error names its own file.
  data::Recording other = SyntheticRecording(2);
  other.demos[1].task = "D";
  try {
    prepare::Prepare({{&at1000, "a.h5"}, {&other, "c.h5"}}, c);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("c.h5: /data/demo_1/task: task 'D'"), std::string::npos) << e.what();
  }
}

TEST(Dataset, RoundTripsThroughHdf5AndRefusesARecording) {
  prepare::PrepareConfig c;
  c.phase_offsets = 2;
  const data::Dataset d = prepare::Prepare(SyntheticRecording(2), c, "synthetic.h5");
  const std::string dir = testing::TempDir();
  const std::string path = dir + "/tempo_dataset_roundtrip.h5";
  data::WriteDataset(path, d);
  const data::Dataset r = data::ReadDataset(path);
  ASSERT_EQ(r.sequences.size(), d.sequences.size());
  EXPECT_EQ(r.input_names, d.input_names);
  EXPECT_EQ(r.tasks, d.tasks);
  EXPECT_EQ(r.rates.model_hz, 50);
  EXPECT_EQ(r.normalisation.input_min, d.normalisation.input_min);
  for (size_t i = 0; i < d.sequences.size(); ++i) {
    EXPECT_EQ(r.sequences[i].inputs, d.sequences[i].inputs);
    EXPECT_EQ(r.sequences[i].targets, d.sequences[i].targets);
    EXPECT_EQ(r.sequences[i].validation, d.sequences[i].validation);
    EXPECT_EQ(r.sequences[i].demo, d.sequences[i].demo);
  }
  const std::string rec_path = dir + "/tempo_dataset_recording.h5";
  data::WriteRecording(rec_path, SyntheticRecording(2));
  try {
    data::ReadDataset(rec_path);
    FAIL() << "a recording was read as a dataset";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a tempo dataset file, got 'recording'"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
  std::filesystem::remove(rec_path);
}

}  // namespace
}  // namespace tempo
