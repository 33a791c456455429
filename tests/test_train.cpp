// The training loop: a short training lowers the validation loss, a stopped and resumed run ends at the same
// weights as an uninterrupted one, and a resume with another config is refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "data/hdf5.h"
#include "prepare/prepare.h"
#include "synthetic_recording.h"
#include "train/trainer.h"

namespace tempo {
namespace {

data::Dataset TinyDataset() {
  prepare::PrepareConfig c;
  c.phase_offsets = 2;
  return prepare::Prepare(testing_data::SyntheticRecording(4), c, "synthetic.h5");
}

train::TrainConfig TinyConfig() {
  train::TrainConfig c;
  c.layers = 2;
  c.hidden = 12;
  c.iterations = 120;
  c.batch_size = 8;
  c.learning_rate = 1e-2;
  c.validation_every = 20;
  c.checkpoint_every = 50;
  c.threads = 1;
  return c;
}

std::string FreshDir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/tempo_train_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

train::TrainOptions Options(const std::string& dir) {
  train::TrainOptions o;
  o.out_dir = dir;
  o.dataset_file = "synthetic.h5";
  o.dataset_sha256 = "0123";
  o.quiet = true;
  return o;
}

// A run stopped after iteration `at`, with a checkpoint, as if interrupted.
train::TrainOptions StoppedAt(const std::string& dir, int64_t at) {
  train::TrainOptions o = Options(dir);
  o.stop_after = at;
  return o;
}

// A run resumed from dir's last checkpoint (stopped again after iteration `stop_after` if it is > 0).
train::TrainOptions Resumed(const std::string& dir, int64_t stop_after = 0) {
  train::TrainOptions o = Options(dir);
  o.resume = true;
  o.stop_after = stop_after;
  return o;
}

std::vector<std::string> CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  return rows;
}

TEST(Train, AShortTrainingLowersTheValidationLossFivefold) {
  const data::Dataset d = TinyDataset();
  const std::string dir = FreshDir("short");
  const train::TrainResult r = train::Train(TinyConfig(), d, Options(dir));
  ASSERT_TRUE(r.finished);
  const std::vector<std::string> rows = CsvRows(dir + "/log.csv");
  ASSERT_EQ(rows.size(), 1u + 6u);  // header and one row every 20 of 120 iterations
  const double first = std::stod(rows[1].substr(rows[1].find(',', rows[1].find(',') + 1) + 1));
  EXPECT_LT(r.validation_loss, first / 5.0)
      << "validation loss " << first << " after 20 iterations, " << r.validation_loss << " after 120";
  // The artifact reproduces the loss the loop measured.
  const model::ModelArtifact m = model::ReadModel(r.model_file);
  EXPECT_NEAR(train::ValidationLoss(m, d), r.validation_loss, 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir + "/model_best.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint_best.h5"));
}

TEST(Train, AResumedRunEndsAtTheSameWeightsAsAnUninterruptedOne) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 60;
  const std::string whole = FreshDir("whole"), parts = FreshDir("parts");
  train::Train(c, d, Options(whole));
  // Between checkpoints: the checkpoint at the stop is what resumes.
  const train::TrainOptions first = StoppedAt(parts, 25);
  const train::TrainResult stopped = train::Train(c, d, first);
  EXPECT_FALSE(stopped.finished);
  EXPECT_EQ(stopped.iteration, 25);
  EXPECT_FALSE(std::filesystem::exists(parts + "/model.h5"));
  const train::TrainOptions second = Resumed(parts);
  const train::TrainResult resumed = train::Train(c, d, second);
  EXPECT_TRUE(resumed.finished);
  const model::ModelArtifact a = model::ReadModel(whole + "/model.h5"),
                             b = model::ReadModel(parts + "/model.h5");
  for (const auto& [name, t] : a.weights) EXPECT_EQ(b.weights.at(name).data, t.data) << name << " differs";
  // The same log but for the times: the row after the resume (iteration 40) is the mean train loss of
  // iterations 21 to 40, half of them before the stop, as in the uninterrupted run.
  auto losses = [](const std::vector<std::string>& rows) {
    std::vector<std::string> out;
    for (const std::string& row : rows) out.push_back(row.substr(0, row.rfind(',')));
    return out;
  };
  EXPECT_EQ(losses(CsvRows(parts + "/log.csv")), losses(CsvRows(whole + "/log.csv")));
}

// Snapshots: one model every snapshot_every iterations, the last one the final model's weights, and a
// resumed run writes the same ones (the same weights) as an uninterrupted run; they do not change training.
TEST(Train, SnapshotsAreTheWeightsOfTheirIterationsAndSurviveAResume) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 60;
  c.snapshot_every = 20;
  const std::string plain = FreshDir("snap_plain"), whole = FreshDir("snap_whole"),
                    parts = FreshDir("snap_parts");
  train::TrainConfig without = c;
  without.snapshot_every = 0;
  train::Train(without, d, Options(plain));
  EXPECT_FALSE(std::filesystem::exists(plain + "/snapshots"));
  train::Train(c, d, Options(whole));
  train::Train(c, d, StoppedAt(parts, 30));
  EXPECT_TRUE(train::Train(c, d, Resumed(parts)).finished);
  const model::ModelArtifact last = model::ReadModel(whole + "/model.h5"),
                             unsnapped = model::ReadModel(plain + "/model.h5");
  for (const auto& [name, t] : last.weights) EXPECT_EQ(unsnapped.weights.at(name).data, t.data) << name;
  std::vector<std::vector<float>> first_weights;
  for (const char* it : {"0000020", "0000040", "0000060"}) {
    const std::string file = std::string("/snapshots/model_") + it + ".h5";
    ASSERT_TRUE(std::filesystem::exists(whole + file)) << file;
    const model::ModelArtifact a = model::ReadModel(whole + file), b = model::ReadModel(parts + file);
    for (const auto& [name, t] : a.weights) EXPECT_EQ(b.weights.at(name).data, t.data) << file << " " << name;
    EXPECT_EQ(nlohmann::json::parse(a.training_json).at("weights_iteration"), std::stoi(it));
    first_weights.push_back(a.weights.begin()->second.data);
  }
  EXPECT_NE(first_weights[0], first_weights[1]);
  EXPECT_EQ(first_weights[2], last.weights.begin()->second.data);  // the last snapshot is the final model
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(whole + "/snapshots"),
                          std::filesystem::directory_iterator()),
            3);
}

// A remedy (`with` against `without`, 40 iterations each) changes every weight, resumes bit for bit from a
// stop at iteration 25, and is part of what a resume must share.
void ExpectRemedyChangesWeightsAndResumes(train::TrainConfig without, train::TrainConfig with,
                                          const std::string& name) {
  const data::Dataset d = TinyDataset();
  without.iterations = with.iterations = 40;
  const std::string a = FreshDir(name + "_without"), whole = FreshDir(name + "_whole"),
                    parts = FreshDir(name + "_parts");
  train::Train(without, d, Options(a));
  train::Train(with, d, Options(whole));
  const train::TrainOptions stopped = StoppedAt(parts, 25);
  train::Train(with, d, stopped);
  const train::TrainOptions resumed = Resumed(parts);
  EXPECT_THROW(train::Train(without, d, resumed), ConfigError);
  EXPECT_TRUE(train::Train(with, d, resumed).finished);
  const model::ModelArtifact wa = model::ReadModel(a + "/model.h5"),
                             ww = model::ReadModel(whole + "/model.h5"),
                             wp = model::ReadModel(parts + "/model.h5");
  for (const auto& [weight, t] : ww.weights) {
    EXPECT_EQ(wp.weights.at(weight).data, t.data) << name << ": " << weight << " differs after the resume";
    EXPECT_NE(wa.weights.at(weight).data, t.data) << name << ": " << weight << " as without the remedy";
  }
}

// Input noise is drawn the same after a resume; a run without it still resumes checkpoints that never knew
// the key (its identity leaves the key out at 0).
TEST(Train, InputNoiseChangesTheWeightsAndResumesBitForBit) {
  train::TrainConfig noisy = TinyConfig();
  noisy.input_noise = 0.05;
  ExpectRemedyChangesWeightsAndResumes(TinyConfig(), noisy, "noise");
}

// Noise set apart for the torques changes what uniform noise learns, and resumes bit for bit.
TEST(Train, NoiseByQuantityChangesTheWeightsAndResumesBitForBit) {
  train::TrainConfig uniform = TinyConfig();
  uniform.input_noise = 0.05;
  train::TrainConfig torques = uniform;
  torques.input_noise_tau = 0.3;
  ExpectRemedyChangesWeightsAndResumes(uniform, torques, "noise_by_quantity");
}

// Windows from the first step (a share of random windows) change the batches.
TEST(Train, FirstWindowsChangeTheWeightsAndResumeBitForBit) {
  train::TrainConfig random = TinyConfig();
  random.window_steps = 4;
  random.window_start = train::WindowStart::kRandom;
  train::TrainConfig first = random;
  first.first_window_fraction = 0.5;
  ExpectRemedyChangesWeightsAndResumes(random, first, "first");
}

// Action chunks: the model predicts chunk_steps steps (its artifact says so, its output layer is that much
// wider), and a stopped run resumes bit for bit.
TEST(Train, ActionChunksChangeTheWeightsAndResumeBitForBit) {
  train::TrainConfig chunks = TinyConfig();
  chunks.chunk_steps = 3;
  ExpectRemedyChangesWeightsAndResumes(TinyConfig(), chunks, "chunks");
  const model::ModelArtifact m = model::ReadModel(testing::TempDir() + "/tempo_train_chunks_whole/model.h5");
  EXPECT_EQ(m.spec.chunk_steps, 3);
  EXPECT_EQ(m.weights.at("fc.bias").shape, (std::vector<int64_t>{27}));
}

// The phase input (with noise, which it is spared): the first layer is one input wider, and a stopped run
// resumes bit for bit.
TEST(Train, ThePhaseInputChangesTheWeightsAndResumesBitForBit) {
  train::TrainConfig noisy = TinyConfig();
  noisy.input_noise = 0.05;
  train::TrainConfig clock = noisy;
  clock.phase_input = true;
  ExpectRemedyChangesWeightsAndResumes(noisy, clock, "phase");
  const model::ModelArtifact m = model::ReadModel(testing::TempDir() + "/tempo_train_phase_whole/model.h5");
  EXPECT_TRUE(m.spec.phase_input);
  EXPECT_EQ(m.weights.at("lstm.weight_ih_l0").shape[1], m.spec.first_input_size());
}

// The weights' moving average: the models written are the average's (every weight other than without it),
// the training under it the same (the checkpoints' /weights equal a plain run's), and a stopped run resumes
// the average bit for bit.
TEST(Train, TheWeightsAverageIsTheModelWrittenAndResumesBitForBit) {
  train::TrainConfig averaged = TinyConfig();
  averaged.ema_decay = 0.9;
  ExpectRemedyChangesWeightsAndResumes(TinyConfig(), averaged, "ema");
  const std::string dir = testing::TempDir() + "/tempo_train_ema_";
  const h5::Reader plain = h5::Reader::Open(dir + "without/checkpoint_last.h5"),
                   with = h5::Reader::Open(dir + "whole/checkpoint_last.h5");
  EXPECT_EQ(plain.ReadVector("/weights/fc/bias"), with.ReadVector("/weights/fc/bias"));
  EXPECT_NE(with.ReadVector("/ema/fc/bias"), with.ReadVector("/weights/fc/bias"));
  const model::ModelArtifact m = model::ReadModel(dir + "whole/model.h5");
  const std::vector<double> ema = with.ReadVector("/ema/fc/bias");
  const std::vector<float>& written = m.weights.at("fc.bias").data;
  ASSERT_EQ(written.size(), ema.size());
  for (size_t i = 0; i < ema.size(); ++i) EXPECT_EQ(written[i], static_cast<float>(ema[i]));
  // The best model is the average's at its best validation, the same after a stop and a resume.
  const std::vector<double> best_ema =
      h5::Reader::Open(dir + "whole/checkpoint_best.h5").ReadVector("/ema/fc/bias");
  const std::vector<float> best = model::ReadModel(dir + "whole/model_best.h5").weights.at("fc.bias").data;
  ASSERT_EQ(best.size(), best_ema.size());
  for (size_t i = 0; i < best.size(); ++i) EXPECT_EQ(best[i], static_cast<float>(best_ema[i]));
  EXPECT_EQ(model::ReadModel(dir + "parts/model_best.h5").weights.at("fc.bias").data, best);
  EXPECT_EQ(CsvRows(dir + "parts/log.csv").size(), CsvRows(dir + "whole/log.csv").size());
}

// A run resumed with --iterations at the checkpoint's step runs no iteration but still ends with a log row,
// a validation and a model at that step.
TEST(Train, ResumedAtItsLastIterationEndsWithARowThere) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 60;
  const std::string dir = FreshDir("at_last");
  const train::TrainOptions first = StoppedAt(dir, 30);  // rows at 20 and 40 of 60; stopped between them
  train::Train(c, d, first);
  c.iterations = 30;
  const train::TrainOptions second = Resumed(dir);
  const train::TrainResult r = train::Train(c, d, second);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.iteration, 30);
  const std::vector<std::string> rows = CsvRows(dir + "/log.csv");
  ASSERT_EQ(rows.size(), 3u);  // header, 20, 30
  EXPECT_EQ(rows[2].substr(0, 3), "30,");
  EXPECT_EQ(rows[2].find("nan"), std::string::npos) << "the mean of iterations 21 to 30: " << rows[2];
  const model::ModelArtifact m = model::ReadModel(r.model_file);
  EXPECT_NEAR(train::ValidationLoss(m, d), r.validation_loss, 1e-6);
}

// A training whose loss turns non-finite stops with a run-time fault at that iteration, and leaves no
// checkpoint or model of non-finite weights. (A dataset file with NaN is refused when read; the NaN here
// stands for a divergence.)
TEST(Train, StopsAtTheFirstNonFiniteLossWithoutWritingIt) {
  data::Dataset d = TinyDataset();
  for (auto& s : d.sequences)
    if (!s.validation) s.targets(1, 0) = std::nan("");
  const std::string dir = FreshDir("diverged");
  try {
    train::Train(TinyConfig(), d, Options(dir));
    FAIL() << "no error";
  } catch (const RuntimeFault& e) {
    EXPECT_NE(std::string(e.what()).find("the train loss is nan at iteration 1 (diverged)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint_last.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/model.h5"));
}

// The same for the validation loss: a NaN there would never be the best, and the run would end without best
// weights to write model_best.h5 from.
TEST(Train, StopsAtANonFiniteValidationLoss) {
  data::Dataset d = TinyDataset();
  for (auto& s : d.sequences)
    if (s.validation) s.targets(1, 0) = std::nan("");
  const std::string dir = FreshDir("validation_nan");
  try {
    train::Train(TinyConfig(), d, Options(dir));
    FAIL() << "no error";
  } catch (const RuntimeFault& e) {
    EXPECT_NE(std::string(e.what()).find("the validation loss is nan at iteration 20"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint_best.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/model.h5"));
}

TEST(Train, RefusesToResumeWithAnotherConfigOrDataset) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 10;
  const std::string dir = FreshDir("mismatch");
  train::Train(c, d, Options(dir));
  train::TrainOptions o = Resumed(dir);
  train::TrainConfig other = c;
  other.hidden = 13;
  EXPECT_THROW(train::Train(other, d, o), ConfigError);
  o.dataset_sha256 = "4567";
  try {
    train::Train(c, d, o);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("trained on another dataset"), std::string::npos) << e.what();
  }
  train::TrainOptions fresh = Options(FreshDir("nothing"));
  fresh.resume = true;
  EXPECT_THROW(train::Train(c, d, fresh), DataError);
}

// A resume needs the best checkpoint the last one names (the end of the run writes model_best.h5 from it):
// without it, or with one of another run, the resume is refused before it trains, and writes no model.
TEST(Train, RefusesToResumeWithoutItsBestCheckpoint) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 60;
  const std::string dir = FreshDir("no_best");
  const train::TrainOptions first = StoppedAt(dir, 50);  // best at a row of 20 or 40
  train::Train(c, d, first);
  std::filesystem::rename(dir + "/checkpoint_best.h5", dir + "/saved_best.h5");
  const train::TrainOptions second = Resumed(dir);
  try {
    train::Train(c, d, second);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint_best.h5: no such file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("records its best validation at iteration"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/model.h5"));
  // The last checkpoint copied over the best one: another iteration than the recorded best.
  std::filesystem::copy_file(dir + "/checkpoint_last.h5", dir + "/checkpoint_best.h5");
  try {
    train::Train(c, d, second);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("is from another run (iteration 50)"), std::string::npos)
        << e.what();
  }
  std::filesystem::rename(dir + "/saved_best.h5", dir + "/checkpoint_best.h5");
  EXPECT_TRUE(train::Train(c, d, second).finished);
  EXPECT_TRUE(std::filesystem::exists(dir + "/model_best.h5"));
}

// Killed after a new best (checkpoint_best.h5 at iteration 40) but before its next checkpoint: the last one
// on disk is older (25). The resume replays 26 to 40, writes that best again, and ends as an uninterrupted
// run.
TEST(Train, ResumesAfterABestWrittenPastItsLastCheckpoint) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 60;
  const std::string whole = FreshDir("whole_best"), dir = FreshDir("best_past_last");
  train::Train(c, d, Options(whole));
  const train::TrainOptions first = StoppedAt(dir, 25);
  train::Train(c, d, first);
  std::filesystem::copy_file(dir + "/checkpoint_last.h5", dir + "/checkpoint_at_25.h5");
  const train::TrainOptions on = Resumed(dir, 45);
  ASSERT_EQ(train::Train(c, d, on).best_iteration, 40);  // a new best at the row of 40
  std::filesystem::copy_file(dir + "/checkpoint_at_25.h5", dir + "/checkpoint_last.h5",
                             std::filesystem::copy_options::overwrite_existing);
  const train::TrainOptions last = Resumed(dir);
  const train::TrainResult r = train::Train(c, d, last);
  EXPECT_TRUE(r.finished);
  for (const char* file : {"/model.h5", "/model_best.h5"}) {
    const model::ModelArtifact a = model::ReadModel(whole + file), b = model::ReadModel(dir + file);
    for (const auto& [name, t] : a.weights) EXPECT_EQ(b.weights.at(name).data, t.data) << file << " " << name;
  }
}

TEST(Train, WindowsAndPaddingAreConfigChoices) {
  const data::Dataset d = TinyDataset();
  train::TrainConfig c = TinyConfig();
  c.iterations = 30;
  c.window_steps = 20;
  c.window_start = train::WindowStart::kRandom;
  c.pad = train::Pad::kMask;
  const train::TrainResult r = train::Train(c, d, Options(FreshDir("windows")));
  EXPECT_TRUE(r.finished);
  EXPECT_TRUE(std::isfinite(r.validation_loss));
}

}  // namespace
}  // namespace tempo
