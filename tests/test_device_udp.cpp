// The pair and the replica behind the device boundary (device/link.h): a recording through the simulated
// Touch's device library or over UDP is the in-process one bit for bit. Over UDP (control/device_packet.h,
// device/server.h): the packets keep what they carry and refuse what is not theirs; a rollout through a
// device server on 127.0.0.1 is the in-process rollout bit for bit, also when every 50th answer is lost (the
// tick is sent again, the torques are not applied twice); a device that falls silent ends the rollout in the
// safe hold within 2 ms of simulated time; an address where nothing answers, or a device that refuses to
// open, is refused naming the address.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <iterator>
#include <thread>

#include "control/device_packet.h"
#include "core/udp.h"
#include "core/version.h"
#include "device/server.h"
#include "record/recorder.h"
#include "run/rollout.h"

namespace tempo {
namespace {

namespace udp = control::udp;

TEST(DevicePacket, EveryKindComesBackAsItWasSent) {
  udp::Packet state;
  state.kind = udp::Kind::kState;
  state.seq = 4000000123u;
  state.flags = udp::kHasPen;
  state.t_s = 1.234;
  state.q_rad = {0.1, -0.2, 1e-300};
  state.tip_m = {0.03, 0.04, -0.05};
  state.force_N = {0.0, -0.0, 1.5};
  udp::Packet open;
  open.kind = udp::Kind::kOpen;
  open.text = R"({"config": {}})";
  udp::Packet tick;
  tick.tau_Nm = {0.25, -0.5, std::nan("")};
  udp::Packet close;
  close.kind = udp::Kind::kClose;
  for (const udp::Packet& p : {state, open, tick, close}) {
    const std::vector<uint8_t> bytes = udp::Encode(p);
    std::string why;
    const std::optional<udp::Packet> back = udp::Decode(bytes.data(), bytes.size(), &why);
    ASSERT_TRUE(back) << why;
    EXPECT_EQ(back->kind, p.kind);
    EXPECT_EQ(back->seq, p.seq);
    EXPECT_EQ(back->flags, p.flags);
    EXPECT_EQ(back->t_s, p.t_s);
    EXPECT_EQ(back->q_rad, p.q_rad);
    EXPECT_EQ(back->tip_m, p.tip_m);
    EXPECT_EQ(back->force_N, p.force_N);
    EXPECT_EQ(back->text, p.text);
    EXPECT_EQ(std::signbit(back->force_N[1]), std::signbit(p.force_N[1]));
    if (p.kind == udp::Kind::kTick) EXPECT_TRUE(std::isnan(back->tau_Nm[2]));
  }
  // The layout is the documented one: 24 header bytes, the body, 4 checksum bytes, little-endian.
  const std::vector<uint8_t> bytes = udp::Encode(state);
  EXPECT_EQ(bytes.size(), 24u + 72u + 4u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "TMPD");
  EXPECT_EQ(bytes[4], 1);     // version
  EXPECT_EQ(bytes[6], 4);     // kState
  EXPECT_EQ(bytes[8], 0x7B);  // 4000000123 = 0xEE6B287B
  EXPECT_EQ(bytes[11], 0xEE);
  EXPECT_EQ(udp::Crc32(reinterpret_cast<const uint8_t*>("123456789"), 9),
            0xCBF43926u);  // CRC-32's check value
}

// The fuzzer's seeds are written by a script from docs/devices.md's table (Python's struct and zlib.crc32):
// an implementation apart from this one, which must read them.
TEST(DevicePacket, ReadsPacketsWrittenFromTheDocumentedLayout) {
  auto read = [](const std::string& name) {
    std::ifstream f(std::string(TEMPO_SOURCE_DIR) + "/fuzz/seeds/packet/" + name, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::string why;
    std::optional<udp::Packet> p = udp::Decode(bytes.data(), bytes.size(), &why);
    EXPECT_TRUE(p) << name << ": " << why;
    if (p) EXPECT_EQ(udp::Encode(*p), bytes) << name;
    return p.value_or(udp::Packet{});
  };
  const udp::Packet state = read("state");
  EXPECT_EQ(state.kind, udp::Kind::kState);
  EXPECT_EQ(state.seq, 7u);
  EXPECT_EQ(state.flags, udp::kHasPen);
  EXPECT_EQ(state.t_s, 0.006);
  EXPECT_EQ(state.q_rad, (std::array<double, 3>{0, 1, 2}));
  EXPECT_EQ(state.force_N, (std::array<double, 3>{6, 7, 8}));
  EXPECT_EQ(read("tick").tau_Nm, (std::array<double, 3>{0.01, -0.02, 0.03}));
  EXPECT_EQ(read("refused").text, "tick 3 out of order: expected 2");
  EXPECT_EQ(read("open").kind, udp::Kind::kOpen);
  EXPECT_EQ(read("close").kind, udp::Kind::kClose);
}

TEST(DevicePacket, WhatIsNotOneIsRefusedWithWhy) {
  udp::Packet tick;
  tick.seq = 7;
  const std::vector<uint8_t> good = udp::Encode(tick);
  auto why_of = [](std::vector<uint8_t> b) {
    std::string why;
    EXPECT_FALSE(udp::Decode(b.data(), b.size(), &why));
    return why;
  };
  std::vector<uint8_t> flipped = good;
  flipped[30] ^= 0x10;
  EXPECT_EQ(why_of(flipped), "checksum mismatch");
  EXPECT_EQ(why_of({good.begin(), good.begin() + 20}), "20 bytes, fewer than a packet's 28");
  std::vector<uint8_t> other = good;
  other[0] = 'X';
  EXPECT_EQ(why_of(other), "not a tempo device packet (no \"TMPD\")");
  std::vector<uint8_t> v2 = good;
  v2[4] = 2;
  EXPECT_EQ(why_of(v2), "protocol version 2; this tempo speaks 1");
  // A body of the wrong size or an unknown kind, with a checksum that matches.
  auto resealed = [](std::vector<uint8_t> b) {
    b.resize(b.size() - 4);
    const uint32_t crc = udp::Crc32(b.data(), b.size());
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(crc >> (8 * i)));
    return b;
  };
  std::vector<uint8_t> short_body(good.begin(), good.end() - 12);
  EXPECT_EQ(why_of(resealed(short_body)), "a tick body of 12 bytes, not 24");
  std::vector<uint8_t> unknown = good;
  unknown[6] = 9;
  EXPECT_EQ(why_of(resealed(unknown)), "unknown kind 9");
  udp::Packet huge;
  huge.kind = udp::Kind::kOpen;
  huge.text.assign(70000, 'x');
  EXPECT_THROW(udp::Encode(huge), std::length_error);
}

TEST(DevicePacket, AddressesAreHostColonPort) {
  std::string host;
  int port = 0;
  EXPECT_TRUE(ParseHostPort("127.0.0.1:5500", host, port));
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 5500);
  EXPECT_TRUE(ParseHostPort("[::1]:9", host, port));
  EXPECT_EQ(host, "::1");
  for (const char* bad : {"127.0.0.1", "127.0.0.1:", ":5500", "h:0", "h:65536", "h:12a", "h:-1"})
    EXPECT_FALSE(ParseHostPort(bad, host, port)) << bad;
  EXPECT_TRUE(ParseHostPort("h:0", host, port, true));
}

// A device server on its own thread, as tempo-device-sim runs one.
class Served {
 public:
  explicit Served(device::DeviceServerOptions o = {}) : server_(o) {
    thread_ = std::thread([this] { server_.Serve([this] { return stop_.load(); }); });
  }
  ~Served() {
    stop_ = true;
    thread_.join();
  }
  int port() const { return server_.port(); }
  const device::DeviceServerStats& stats() const { return server_.stats(); }  // after the rollout: no race

 private:
  device::DeviceServer server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

run::RunConfig OverUdp(int port, double timeout_ms) {
  nlohmann::json j = run::RunConfigToJson(run::LoadRunConfig(DataDir() + "/configs/run.json"));
  j["device"] = {{"udp", "127.0.0.1:" + std::to_string(port)}, {"timeout_ms", timeout_ms}};
  return run::ReadRunConfig(JsonReader(j, "udp.json"));
}

void ExpectSameRollout(const run::RolloutResult& a, const run::RolloutResult& b) {
  EXPECT_EQ(a.log.replica.q_rad, b.log.replica.q_rad);
  EXPECT_EQ(a.log.replica.tau_res_Nm, b.log.replica.tau_res_Nm);
  EXPECT_EQ(a.log.primary.q_rad, b.log.primary.q_rad);
  EXPECT_EQ(a.log.pen_tip_m, b.log.pen_tip_m);
  EXPECT_EQ(a.log.contact_force_N, b.log.contact_force_N);
  EXPECT_EQ(a.verdict.success, b.verdict.success);
  EXPECT_EQ(a.verdict.reason, b.verdict.reason);
  EXPECT_EQ(a.verdict.completion_time_s, b.verdict.completion_time_s);
}

TEST(ReplicaOverUdp, IsTheInProcessRolloutBitForBitAlsoWhenEveryFiftiethAnswerIsLost) {
  const run::RunConfig in_process = run::LoadRunConfig(DataDir() + "/configs/run.json");
  const model::ModelArtifact m = model::ReadModel(DataDir() + "/../models/sl-ti.json");
  run::RolloutOptions o;
  o.perturbation = run::DrawPerturbation({}, 17);
  const run::RolloutResult a = run::Rollout(m, "sl-ti.json", in_process, "A", 3.0, o);
  ASSERT_TRUE(a.verdict.success) << judge::ReasonName(
      a.verdict.reason);  // it writes: the pen is on the paper
  EXPECT_GT(a.log.contact_force_N.cwiseAbs().maxCoeff(), 0.1);
  {
    Served device;
    const run::RunConfig c = OverUdp(device.port(), 200.0);
    EXPECT_EQ(run::RunConfigToJson(c)["device"]["udp"], "127.0.0.1:" + std::to_string(device.port()));
    const run::RolloutResult b = run::Rollout(m, "sl-ti.json", c, "A", 3.0, o);
    ExpectSameRollout(a, b);
    EXPECT_FALSE(b.held);
    EXPECT_EQ(b.device.transport, "udp");
    EXPECT_EQ(b.device.exchanges, a.log.size());
    EXPECT_EQ(b.device.lost, 0);
    EXPECT_EQ(run::RolloutSummary(b)["device"]["lost"], 0);
  }
  // Every 50th answer left unsent: the tick goes again after the timeout and is answered from memory.
  device::DeviceServerOptions lossy;
  lossy.drop_every = 50;
  Served device(lossy);
  // (25 ms: a loaded machine may delay an answer past a shorter timeout, and then the tick goes again too)
  const run::RunConfig c = OverUdp(device.port(), 25.0);
  const run::RolloutResult b = run::Rollout(m, "sl-ti.json", c, "A", 3.0, o);
  ExpectSameRollout(a, b);
  EXPECT_EQ(device.stats().dropped, a.log.size() / 50);  // the server is idle between rollouts
  EXPECT_GE(b.device.lost, a.log.size() / 50);
  EXPECT_EQ(run::RolloutSummary(b)["device"]["lost"], b.device.lost);
  // The baseline's trial too: a demonstration played back on the replica.
  const run::RunConfig plain = run::LoadRunConfig(DataDir() + "/configs/run.json");
  const robot::RobotModel truth(sim::LoadRobotOf(plain.record.sim));
  data::Recording demos;
  demos.demos.push_back(record::RecordDemonstration(
      plain.record, truth, writing::LoadLetter(plain.record.letters_dir, "B"), {"B", 3.0, 0, 11}));
  const run::RolloutResult base_a = run::RolloutBaseline(demos, "demos.h5", plain, "B", 1.0, 0, o);
  const run::RolloutResult base_b = run::RolloutBaseline(demos, "demos.h5", c, "B", 1.0, 0, o);
  ExpectSameRollout(base_a, base_b);
  EXPECT_GT(base_b.device.lost, 0);
  EXPECT_EQ(device.stats().repeats, b.device.lost + base_b.device.lost);
}

// The pair through the device boundary: the primary's device applies the operator's hand, the replica's the
// paper and (a disturbed demonstration) the pushes; both arms through a device library, then over UDP.
TEST(RecordingThroughDevices, IsTheInProcessRecordingBitForBit) {
  record::RecordConfig c = record::LoadRecordConfig(DataDir() + "/configs/record.json");
  c.op.disturbance.force_N = 0.5;
  c.op.lag_correction_s = 0.3;
  const robot::RobotModel truth(sim::LoadRobotOf(c.sim));
  const writing::LetterTemplate letter = writing::LoadLetter(c.letters_dir, "B");
  const record::DemoSpec spec{"B", 4.0, 0, 12345};
  const data::Demonstration a = record::RecordDemonstration(c, truth, letter, spec);
  EXPECT_GT(a.contact_force_N.col(2).maxCoeff(), 0.2);  // it writes
  Served device;
  for (const nlohmann::json& link :
       {nlohmann::json{{"plugin", TEMPO_SIM_DEVICE}},
        nlohmann::json{{"udp", "127.0.0.1:" + std::to_string(device.port())}, {"timeout_ms", 200}}}) {
    nlohmann::json j = record::RecordConfigToJson(c);
    j["device"] = link;
    const record::RecordConfig linked = record::ReadRecordConfig(JsonReader(j, "record.json"));
    ASSERT_TRUE(linked.device.has_value());
    EXPECT_EQ(record::RecordConfigToJson(linked)["device"], device::LinkToJson(*linked.device));
    const data::Demonstration b = record::RecordDemonstration(linked, truth, letter, spec);
    for (const auto& [x, y] : {std::pair{&a.primary, &b.primary}, std::pair{&a.replica, &b.replica}}) {
      EXPECT_EQ(x->q_rad, y->q_rad) << link.dump();
      EXPECT_EQ(x->dq_radps, y->dq_radps) << link.dump();
      EXPECT_EQ(x->tau_res_Nm, y->tau_res_Nm) << link.dump();
      EXPECT_EQ(x->tau_ref_Nm, y->tau_ref_Nm) << link.dump();
    }
    EXPECT_EQ(a.pen_tip_m, b.pen_tip_m) << link.dump();
    EXPECT_EQ(a.contact_force_N, b.contact_force_N) << link.dump();
    EXPECT_EQ(a.t_s, b.t_s);
    EXPECT_EQ(a.measured_time_s, b.measured_time_s);
    EXPECT_EQ(a.contact_lost_ticks, b.contact_lost_ticks);
    EXPECT_EQ(a.saturation_ticks, b.saturation_ticks);
  }
  // Without the operator's hand the primary would not move: the forces are what the devices were opened with.
  nlohmann::json j = record::RecordConfigToJson(c);
  EXPECT_FALSE(j.contains("device"));
}

TEST(ReplicaOverUdp, ADeviceThatFallsSilentEndsTheRolloutInTheSafeHoldWithinTwoTicks) {
  device::DeviceServerOptions dying;
  dying.silent_after_ticks = 1500;
  Served device(dying);
  const run::RunConfig c = OverUdp(device.port(), 200.0);  // long: no answer is late before the silence
  const model::ModelArtifact m = model::ReadModel(DataDir() + "/../models/sl-ti.json");
  const run::RolloutResult r = run::Rollout(m, "sl-ti.json", c, "A", 3.0, {});
  EXPECT_TRUE(r.held);
  EXPECT_EQ(r.hold_reason, "device lost");
  EXPECT_EQ(r.ended_early.reason, "device lost");
  EXPECT_NE(r.ended_early.detail.find("stopped answering: no answer to tick 1501"), std::string::npos)
      << r.ended_early.detail;
  EXPECT_EQ(r.log.size(), 1500);  // the 1500 answered ticks, every row whole
  EXPECT_EQ(r.hold_at_s, r.ended_early.at_s);
  EXPECT_LE(r.hold_at_s - r.log.t_s.back(), 0.002);  // the last answer's time to the hold
  EXPECT_EQ(r.device.lost, 2);                       // the tick and its repeat
  const nlohmann::json s = run::RolloutSummary(r);
  EXPECT_EQ(s["safe_hold"]["reason"], "device lost");
  EXPECT_EQ(s["ended_early"]["detail"], r.ended_early.detail);
}

TEST(ReplicaOverUdp, NoDeviceOrARefusedOpenIsRefusedNamingTheAddress) {
  const model::ModelArtifact m = model::ReadModel(DataDir() + "/../models/sl-ti.json");
  int free_port = 0;
  {
    const UdpSocket probe = UdpSocket::Bind("127.0.0.1", 0);
    free_port = probe.port();
  }  // closed: nothing listens there now
  try {
    run::Rollout(m, "sl-ti.json", OverUdp(free_port, 5.0), "A", 3.0, {});
    ADD_FAILURE() << "opened a device where none is";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("udp://127.0.0.1:" + std::to_string(free_port) +
                                         ": /: the device did not open: nothing listens there"),
              std::string::npos)
        << e.what();
  }
  Served device;
  nlohmann::json j = run::RunConfigToJson(OverUdp(device.port(), 5.0));
  j["device"]["config"] = {{"port", 3}};  // the simulated device takes no settings: it refuses the open
  try {
    run::Rollout(m, "sl-ti.json", run::ReadRunConfig(JsonReader(j, "udp.json")), "A", 3.0, {});
    ADD_FAILURE() << "opened with settings the device refuses";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("the device did not open: open config: /config/port"),
              std::string::npos)
        << e.what();
  }
  for (const auto& [device_json, expected] :
       {std::pair{nlohmann::json{{"udp", "localhost"}}, "udp.json: /device/udp: expected \"HOST:PORT\""},
        std::pair{nlohmann::json{{"udp", "h:70000"}}, "udp.json: /device/udp: expected \"HOST:PORT\""},
        std::pair{nlohmann::json{{"udp", "h:1"}, {"timeout_ms", 0}}, "udp.json: /device/timeout_ms"},
        std::pair{nlohmann::json{{"udp", "h:1"}, {"plugin", "x.so"}}, "udp.json: /device: expected \"sim\""},
        std::pair{nlohmann::json{{"plugin", "x.so"}, {"timeout_ms", 3}}, "udp.json: /device/timeout_ms"}}) {
    nlohmann::json bad = run::RunConfigToJson(run::LoadRunConfig(DataDir() + "/configs/run.json"));
    bad["device"] = device_json;
    try {
      run::ReadRunConfig(JsonReader(bad, "udp.json"));
      ADD_FAILURE() << "accepted " << device_json.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace tempo
