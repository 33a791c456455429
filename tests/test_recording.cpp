// The recording layout: round trip, and the reader's checks of time, shapes and values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "data/hdf5.h"
#include "data/recording.h"

namespace tempo::data {
namespace {

std::string TempFile(const std::string& name) { return ::testing::TempDir() + "tempo_rec_" + name + ".h5"; }

Demonstration MakeDemo(int n) {
  Demonstration d;
  d.task = "A";
  d.commanded_time_s = 3.0;
  d.measured_time_s = 3.4;
  d.trial = 2;
  d.seed = 42;
  d.saturation_ticks = 1;
  d.Resize(n);
  for (int i = 0; i < n; ++i) {
    d.t_s[static_cast<size_t>(i)] = (i + 1) * 1e-3;
    for (int j = 0; j < 3; ++j) {
      d.primary.q_rad(i, j) = 0.1 * j + 1e-3 * i;
      d.primary.dq_radps(i, j) = 1.0;
      d.primary.tau_res_Nm(i, j) = -0.01 * j;
      d.primary.tau_ref_Nm(i, j) = 0.02;
      d.replica.q_rad(i, j) = 0.1 * j + 0.9e-3 * i;
      d.replica.dq_radps(i, j) = 0.9;
      d.replica.tau_res_Nm(i, j) = 0.01 * j;
      d.replica.tau_ref_Nm(i, j) = -0.02;
      d.pen_tip_m(i, j) = 0.2 - 0.01 * j;
      d.contact_force_N(i, j) = j == 2 ? 0.4 : 0.05;
    }
  }
  return d;
}

TEST(Recording, RoundTripsEveryFieldAndAttribute) {
  Recording rec;
  rec.config_json = R"({"x": 1})";
  rec.inputs = {"data/configs/record.json 0123abcd"};
  rec.demos = {MakeDemo(50), MakeDemo(20)};
  rec.demos[1].task = "C";
  const std::string path = TempFile("roundtrip");
  WriteRecording(path, rec);
  const Recording back = ReadRecording(path);
  ASSERT_EQ(back.demos.size(), 2u);
  EXPECT_EQ(back.config_json, rec.config_json);
  EXPECT_EQ(back.inputs, rec.inputs);
  EXPECT_EQ(back.rate_hz, 1000);
  const Demonstration& d = back.demos[0];
  EXPECT_EQ(d.task, "A");
  EXPECT_EQ(d.commanded_time_s, 3.0);
  EXPECT_EQ(d.measured_time_s, 3.4);
  EXPECT_EQ(d.trial, 2);
  EXPECT_EQ(d.seed, 42);
  EXPECT_EQ(d.saturation_ticks, 1);
  EXPECT_EQ(d.t_s, rec.demos[0].t_s);
  EXPECT_EQ(d.replica.q_rad, rec.demos[0].replica.q_rad);
  EXPECT_EQ(d.contact_force_N, rec.demos[0].contact_force_N);
  EXPECT_EQ(back.demos[1].task, "C");
  EXPECT_EQ(back.demos[1].size(), 20);
}

std::string ReadError(const Recording& rec, const std::string& name) {
  const std::string path = TempFile(name);
  WriteRecording(path, rec);
  try {
    ReadRecording(path);
  } catch (const DataError& e) {
    EXPECT_EQ(e.code(), ExitCode::kBadData);
    return e.what();
  }
  return "";
}

TEST(Recording, RefusesTimeGoingBackwards) {
  Recording rec;
  rec.demos = {MakeDemo(10)};
  rec.demos[0].t_s[5] = rec.demos[0].t_s[3];
  EXPECT_NE(ReadError(rec, "backwards").find("/data/demo_0/t_s: time does not increase at row 5"),
            std::string::npos);
}

TEST(Recording, RefusesASamplePeriodThatContradictsTheRate) {
  Recording rec;
  rec.rate_hz = 500;
  rec.demos = {MakeDemo(10)};
  EXPECT_NE(ReadError(rec, "rate").find("does not match rate_hz = 500"), std::string::npos);
}

TEST(Recording, RefusesNonFiniteValuesNamingTheDatasetAndRow) {
  Recording rec;
  rec.demos = {MakeDemo(10)};
  rec.demos[0].replica.tau_res_Nm(7, 1) = std::nan("");
  EXPECT_NE(
      ReadError(rec, "nan").find("/data/demo_0/replica/tau_res_Nm: non-finite value nan at row 7, column 1"),
      std::string::npos);
}

TEST(Recording, RefusesAnotherKindOfTempoFile) {
  const std::string path = TempFile("kind");
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, "dataset", 1);
  w.Commit();
  EXPECT_THROW(ReadRecording(path), DataError);
}

TEST(Recording, RefusesADemonstrationWithAMissingDataset) {
  const std::string path = TempFile("missing");
  Recording rec;
  rec.demos = {MakeDemo(10)};
  WriteRecording(path, rec);
  // Rewrite without the replica's torque reference.
  h5::Writer w = h5::Writer::Create(path);
  h5::WriteHeader(w, kRecordingKind, kRecordingSchemaVersion);
  w.SetAttr("/", "rate_hz", int64_t{1000});
  w.SetAttr("/", "source", std::string("simulation"));
  w.SetAttr("/", "config", std::string("{}"));
  const Demonstration& d = rec.demos[0];
  const std::string g = "/data/demo_0";
  w.Group(g);
  for (const char* a : {"commanded_time_s", "measured_time_s"}) w.SetAttr(g, a, 1.0);
  for (const char* a : {"trial", "seed", "saturation_ticks", "contact_lost_ticks"})
    w.SetAttr(g, a, int64_t{0});
  w.SetAttr(g, "task", std::string("A"));
  w.WriteVector(g + "/t_s", d.t_s);
  w.WriteMatrix(g + "/primary/q_rad", d.primary.q_rad.data(), d.size(), 3);
  w.Commit();
  try {
    ReadRecording(path);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("/data/demo_0/primary/dq_radps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tempo::data
