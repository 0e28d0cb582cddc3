// perfect_tracking_hal.cpp - an example HAL in C++17 on libsidestep_hal.
//
// What it does, every 5 ms on an absolute CLOCK_MONOTONIC schedule (like
// `sidestep fake-hw`): takes the newest joint targets, moves its joints there
// (a perfect-tracking plant: q <- q_target, qdot = the step over the period),
// publishes a sensor snapshot and notifies <prefix>/sensors_ready, and reads
// the controller's telemetry (the smallest pair distance). It starts at the
// configured stance (config/robots/coman.toml joints.stance_rad).
//
// With the controller on its own clock (`--trigger clock`, the default), two
// free-running 5 ms schedules alias: when their phases are close, scheduling
// jitter makes one snapshot miss its tick and the next one serve two. So the HAL
// puts its releases half a period after the controller's ticks (read from the
// targets' source timestamps) and re-phases when the controller re-anchors after
// a stall. Under `--trigger sensor` the controller follows the HAL instead, and
// with `--synchronous` the HAL waits after each notification for the target that
// answers that very snapshot (its `input_sensor_sequence`) before the next release:
// a target for every snapshot however loaded the machine is, as an EtherCAT master
// that runs the controller inside its cycle would have it. It stops waiting when a
// controller tick that began after the notification answered an older snapshot
// (the controller refused this one as stale or implausible), or after 1 s.
//
// The plant has no floating-base model and no foot sensors: it reports a level
// pelvis (identity quaternion, no rotation, gravity on z; the gait keeps the
// pelvis level) and CONTACT_UNKNOWN for both feet.
//
// What it must never do: apply a target the library refused or one holding a
// non-finite value, block on anything but the period sleep, or leave without
// closing its handle (SIGINT/SIGTERM stop the loop; it then exits 0).
//
// Usage: perfect_tracking_hal --prefix P [--report FILE] [--synchronous]
// Prints "perfect_tracking_hal: ready" on stderr once open, a progress line every
// 200 snapshots, and at exit a JSON report on stdout (and to --report).
//
// Build (see README "C and C++ HALs"):
//   g++ -std=c++17 -O2 -I bindings/c perfect_tracking_hal.cpp $(pkg-config --libs sidestep-hal)

#include <sidestep_hal.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <string>

namespace {

constexpr uint32_t kJointCount = 12;               // COMAN's legs: 6 per leg, left first
constexpr uint64_t kPeriodNs = 5'000'000;          // config/robots/coman.toml robot.period_s
constexpr double kPeriodS = kPeriodNs * 1e-9;
constexpr uint64_t kProgressEvery = 200;           // snapshots between progress lines
constexpr uint64_t kAnswerTimeoutNs = 1'000'000'000;  // --synchronous: longest wait
// Stance per leg: HipSag, HipLat, HipYaw, KneeSag, AnkLat, AnkSag (rad).
constexpr double kStanceLegRad[6] = {-0.4363323, 0.0, 0.0, 0.8726646, 0.0, -0.4363323};

volatile std::sig_atomic_t g_stop = 0;

extern "C" void on_signal(int) { g_stop = 1; }

uint64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<uint64_t>(ts.tv_nsec);
}

// Sleeps until `deadline_ns`; a signal ends the sleep early so the loop sees g_stop.
void sleep_until(uint64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000u);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000u);
  while (!g_stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// SIGINT and SIGTERM set g_stop; no SA_RESTART, so the sleep returns at once.
void install_stop_handler() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool all_finite(const double *v, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// What the run did, written as JSON at exit.
struct Report {
  uint64_t snapshots_published = 0;
  uint64_t targets_received = 0;
  uint64_t targets_rejected = 0;       // refused by the library (SAMPLE_REJECTED, JOINT_COUNT)
  uint64_t targets_non_finite = 0;     // accepted by the library yet holding a NaN/Inf: must stay 0
  uint64_t targets_holding = 0;        // with SIDESTEP_FAULT_HOLD set
  uint64_t snapshots_with_target = 0;  // distinct input_sensor_sequence values seen
  uint64_t first_sequence_with_target = 0;
  uint64_t last_sequence_with_target = 0;
  uint64_t telemetry_samples = 0;
  uint64_t telemetry_with_pairs = 0;
  double min_distance_m = std::numeric_limits<double>::infinity();
  uint64_t rephasings = 0;             // release schedule moved to the controller's phase
  uint64_t answers_missed = 0;         // --synchronous: snapshots not answered (after the first answer)
  uint64_t other_errors = 0;           // any other non-OK return
  std::string last_error = "none";
  double q_rad[kJointCount] = {};
};

void note_error(Report &r, int code) {
  ++r.other_errors;
  r.last_error = sidestep_hal_error_name(code);
}

std::string json(const Report &r, const char *prefix) {
  std::string s = "{\n";
  auto field = [&s](const char *key, const std::string &value, bool last = false) {
    s += "  \"";
    s += key;
    s += "\": ";
    s += value;
    s += last ? "\n" : ",\n";
  };
  auto num = [](double v) {
    if (!std::isfinite(v)) return std::string("null");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  field("prefix", std::string("\"") + prefix + "\"");
  field("snapshots_published", std::to_string(r.snapshots_published));
  field("targets_received", std::to_string(r.targets_received));
  field("targets_rejected", std::to_string(r.targets_rejected));
  field("targets_non_finite", std::to_string(r.targets_non_finite));
  field("targets_holding", std::to_string(r.targets_holding));
  field("snapshots_with_target", std::to_string(r.snapshots_with_target));
  field("first_sequence_with_target", std::to_string(r.first_sequence_with_target));
  field("last_sequence_with_target", std::to_string(r.last_sequence_with_target));
  field("telemetry_samples", std::to_string(r.telemetry_samples));
  field("telemetry_with_pairs", std::to_string(r.telemetry_with_pairs));
  field("min_distance_m", num(r.min_distance_m));
  field("rephasings", std::to_string(r.rephasings));
  field("other_errors", std::to_string(r.other_errors));
  field("answers_missed", std::to_string(r.answers_missed));
  field("last_error", "\"" + r.last_error + "\"");
  std::string q = "[";
  for (uint32_t i = 0; i < kJointCount; ++i) q += (i ? ", " : "") + num(r.q_rad[i]);
  field("last_q_rad", q + "]", true);
  return s + "}\n";
}

// Moves the release schedule half a period after the controller's tick at
// `tick_ns`, when it is more than a quarter period off (not chasing jitter).
void align_phase(uint64_t tick_ns, uint64_t &release_ns, Report &r) {
  const int64_t period = static_cast<int64_t>(kPeriodNs);
  const int64_t want = static_cast<int64_t>((tick_ns + kPeriodNs / 2) % kPeriodNs);
  const int64_t have = static_cast<int64_t>(release_ns % kPeriodNs);
  int64_t error = (want - have) % period;  // in (-period, period)
  if (error > period / 2) error -= period;
  if (error < -period / 2) error += period;
  if (error > period / 4 || error < -period / 4) {
    release_ns = static_cast<uint64_t>(static_cast<int64_t>(release_ns) + error);
    ++r.rephasings;
  }
}

// Takes the newest targets; applies them when valid (perfect tracking). Returns
// the controller's tick time of a new target, 0 when none was taken; `answered`
// is the snapshot sequence the taken target answers (unchanged when none).
uint64_t take_targets(SidestepHal hal, Report &r, double *q_target_rad, uint64_t &answered) {
  SidestepJointTargetsV1 t;
  int is_new = 0;
  const int rc = sidestep_hal_read_targets(hal, &t, &is_new);
  if (rc == SIDESTEP_HAL_ERROR_SAMPLE_REJECTED || rc == SIDESTEP_HAL_ERROR_JOINT_COUNT) {
    ++r.targets_rejected;
    return 0;
  }
  if (rc != SIDESTEP_HAL_OK) {
    note_error(r, rc);
    return 0;
  }
  if (!is_new) return 0;
  ++r.targets_received;
  if ((t.fault_flags & SIDESTEP_FAULT_HOLD) != 0u) ++r.targets_holding;
  if (!all_finite(t.q_target_rad, kJointCount) || !all_finite(t.qdot_target_rad_s, kJointCount)) {
    ++r.targets_non_finite;
    return 0;
  }
  if (t.input_sensor_sequence != r.last_sequence_with_target) {
    if (r.snapshots_with_target == 0) r.first_sequence_with_target = t.input_sensor_sequence;
    ++r.snapshots_with_target;
    r.last_sequence_with_target = t.input_sensor_sequence;
  }
  std::memcpy(q_target_rad, t.q_target_rad, sizeof(double) * kJointCount);
  answered = t.input_sensor_sequence;
  return t.header.source_timestamp_ns;
}

// --synchronous: polls (20 us apart) until the target answering snapshot
// `sequence` arrives. Gives up (counted in answers_missed) when a controller tick
// that started after the notification answered an older snapshot (the controller
// refused this one: stale or implausible; waiting longer would only collect its
// holds) or after 1 s without one.
void await_answer(SidestepHal hal, Report &r, double *q_target_rad, uint64_t sequence,
                  uint64_t notified_ns) {
  const uint64_t give_up_ns = notified_ns + kAnswerTimeoutNs;
  uint64_t answered = 0;
  while (!g_stop) {
    const uint64_t tick_ns = take_targets(hal, r, q_target_rad, answered);
    if (answered == sequence) return;
    const bool passed_over = tick_ns >= notified_ns;
    if (passed_over || monotonic_ns() >= give_up_ns) {
      // Until the controller has answered one snapshot it may still be connecting
      // (its ticks before then answer nothing): only later ones count.
      if (r.snapshots_with_target > 0) ++r.answers_missed;
      return;
    }
    sleep_until(monotonic_ns() + 20'000);
  }
}

// Reads every telemetry sample waiting; keeps the smallest pair distance.
void drain_telemetry(SidestepHal hal, Report &r) {
  SidestepTelemetryV2 tel;
  for (;;) {
    int is_new = 0;
    const int rc = sidestep_hal_read_telemetry(hal, &tel, &is_new);
    if (rc != SIDESTEP_HAL_OK) {
      note_error(r, rc);
      return;
    }
    if (!is_new) return;
    ++r.telemetry_samples;
    if (tel.pair_count > 0) {
      ++r.telemetry_with_pairs;
      if (tel.min_distance_m < r.min_distance_m) r.min_distance_m = tel.min_distance_m;
    }
  }
}

// The plant's measured state as a snapshot (the library stamps the header).
void fill_snapshot(SidestepSensorSnapshotV2 &s, const double *q_rad, const double *qdot_rad_s,
                   uint64_t read_ns) {
  std::memset(&s, 0, sizeof s);
  s.header.source_timestamp_ns = read_ns;
  s.joint_count = kJointCount;
  s.foot_contact[SIDESTEP_LEG_LEFT] = SIDESTEP_CONTACT_UNKNOWN;
  s.foot_contact[SIDESTEP_LEG_RIGHT] = SIDESTEP_CONTACT_UNKNOWN;
  s.imu_valid = 1;
  s.world_q_pelvis[0] = 1.0;  // level pelvis [w, x, y, z]
  s.pelvis_acceleration_m_s2[2] = 9.81;
  std::memcpy(s.q_rad, q_rad, sizeof(double) * kJointCount);
  std::memcpy(s.qdot_rad_s, qdot_rad_s, sizeof(double) * kJointCount);
}

}  // namespace

int main(int argc, char **argv) {
  const char *prefix = nullptr;
  const char *report_path = nullptr;
  bool synchronous = false;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--synchronous") == 0) {
      synchronous = true;
      ++positional;
      continue;
    }
    if (i + 1 >= argc) break;
    if (std::strcmp(argv[i], "--prefix") == 0) {
      prefix = argv[i + 1];
    } else if (std::strcmp(argv[i], "--report") == 0) {
      report_path = argv[i + 1];
    } else {
      std::fprintf(stderr, "perfect_tracking_hal: unknown option %s\n", argv[i]);
      return 2;
    }
    ++i;
  }
  if (prefix == nullptr || (argc - 1 - positional) % 2 != 0) {
    std::fprintf(stderr, "usage: perfect_tracking_hal --prefix P [--report FILE] [--synchronous]\n");
    return 2;
  }
  install_stop_handler();

  SidestepHal hal = SIDESTEP_HAL_INVALID_HANDLE;
  const int opened = sidestep_hal_open(prefix, kJointCount, &hal);
  if (opened != SIDESTEP_HAL_OK) {
    std::fprintf(stderr, "perfect_tracking_hal: open failed: %s\n", sidestep_hal_error_name(opened));
    return 1;
  }
  std::fprintf(stderr, "perfect_tracking_hal: ready on %s\n", prefix);

  Report r;
  double q_rad[kJointCount];
  double q_target_rad[kJointCount];
  double qdot_rad_s[kJointCount] = {};
  for (uint32_t i = 0; i < kJointCount; ++i) q_rad[i] = q_target_rad[i] = kStanceLegRad[i % 6];

  SidestepSensorSnapshotV2 snapshot;
  uint64_t release_ns = monotonic_ns() + kPeriodNs;
  while (!g_stop) {
    sleep_until(release_ns);
    if (g_stop) break;
    const uint64_t wake_ns = monotonic_ns();
    // Late by more than a period (the host stalled us): skip the missed releases.
    release_ns += ((wake_ns - release_ns) / kPeriodNs + 1) * kPeriodNs;
    // The sample is stamped with its cycle's slot, not the (late) wake-up, as a bus
    // master with synchronised clocks stamps it: snapshots stay >= a period apart
    // in time when a stall makes two wake-ups close, as the motion they carry is.
    const uint64_t slot_ns = release_ns - kPeriodNs;

    uint64_t answered = 0;
    const uint64_t tick_ns = take_targets(hal, r, q_target_rad, answered);
    if (tick_ns != 0 && !synchronous) align_phase(tick_ns, release_ns, r);
    for (uint32_t i = 0; i < kJointCount; ++i) {
      qdot_rad_s[i] = (q_target_rad[i] - q_rad[i]) / kPeriodS;
      q_rad[i] = q_target_rad[i];
    }
    fill_snapshot(snapshot, q_rad, qdot_rad_s, slot_ns);
    uint64_t sequence = 0;
    int rc = sidestep_hal_publish_sensors(hal, &snapshot, &sequence);
    if (rc == SIDESTEP_HAL_OK) {
      ++r.snapshots_published;
      if (r.snapshots_published % kProgressEvery == 0) {
        std::fprintf(stderr, "perfect_tracking_hal: progress snapshots=%llu targets=%llu\n",
                     static_cast<unsigned long long>(r.snapshots_published),
                     static_cast<unsigned long long>(r.targets_received));
      }
      const uint64_t notified_ns = monotonic_ns();
      rc = sidestep_hal_notify(hal);
      if (rc == SIDESTEP_HAL_OK && synchronous) {
        await_answer(hal, r, q_target_rad, sequence, notified_ns);
      }
    }
    if (rc != SIDESTEP_HAL_OK) note_error(r, rc);
    drain_telemetry(hal, r);
  }

  drain_telemetry(hal, r);
  std::memcpy(r.q_rad, q_rad, sizeof q_rad);
  const int closed = sidestep_hal_close(hal);
  if (closed != SIDESTEP_HAL_OK) note_error(r, closed);
  const std::string text = json(r, prefix);
  std::fputs(text.c_str(), stdout);
  if (report_path != nullptr) {
    std::FILE *f = std::fopen(report_path, "w");
    if (f == nullptr || std::fputs(text.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "perfect_tracking_hal: cannot write %s\n", report_path);
      return 1;
    }
  }
  return closed == SIDESTEP_HAL_OK ? 0 : 1;
}
