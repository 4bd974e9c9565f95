// Sequence flight over BatchSim (see harness/sequence_run.h).
#include "harness/sequence_run.h"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "harness/env_core.h"
#include "harness/observation.h"
#include "harness/task.h"
#include "physics/batch_sim.h"
#include "physics/randomization.h"

namespace gear::harness {
namespace {

constexpr double kPi = 3.141592653589793;

// heading of the body x axis; while the nose points straight up or down (mid-loop) the
// thrust axis, reversed, points along the heading instead
double heading(const physics::QuadState& s) {
  const Eigen::Matrix3d R = s.R_wb();
  if (std::hypot(R(0, 0), R(1, 0)) > 0.2) return std::atan2(R(1, 0), R(0, 0));
  const double sign = R(2, 0) > 0 ? 1.0 : -1.0;  // nose up: −z_b points forward
  return std::atan2(-sign * R(1, 2), -sign * R(0, 2));
}

// the step's geometry given the state at which it begins
TaskGeometry resolve_geometry(const SequenceStep& st, const physics::QuadState& s) {
  TaskGeometry g = st.geometry;
  if (st.anchor_from_state) g.anchor_w = s.p_w;
  if (st.psi_from_state) g.psi_w = heading(s);
  return g;
}

// start state of repetition i (nominal without randomisation)
void draw_sequence_start(const Sequence& seq, bool randomize, const physics::QuadParams& params,
                         Rng& rng, physics::QuadState& s) {
  const SequenceRandomization& z = seq.randomize;
  s = physics::QuadState{};
  s.p_w = seq.start.p_w;
  s.v_w = seq.start.v_w;
  double yaw = seq.start.yaw_rad, tilt = 0, axis = 0;
  if (randomize) {
    s.p_w += z.position_m * std::cbrt(rng.uniform()) * random_unit(rng);
    yaw += rng.symmetric(z.yaw_rad);
    tilt = z.tilt_rad * rng.uniform();
    axis = rng.symmetric(kPi);
    s.v_w += z.velocity_m_s * rng.uniform() * random_unit(rng);
    s.omega_b = z.rate_rad_s * rng.uniform() * random_unit(rng);
  }
  s.p_w.z() = std::max(s.p_w.z(), kMinStartAltitudeM);
  s.q_wb = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0));
  s.motor_thrust_n.setConstant(
      std::min(params.hover_thrust_n() / 4.0, params.dynamics.motor_f_max_n));
}

// newlines waiting on stdin (non-blocking); closed once stdin reaches its end
class StdinPresses {
 public:
  int poll_presses() {
    if (closed_) return 0;
    int n = 0;
    for (;;) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0 || !(p.revents & (POLLIN | POLLHUP))) return n;
      char buf[256];
      const ssize_t got = ::read(STDIN_FILENO, buf, sizeof buf);
      if (got <= 0) {
        closed_ = true;
        return n;
      }
      n += int(std::count(buf, buf + got, '\n'));
    }
  }

 private:
  bool closed_ = false;
};

struct Slot {
  int episode = -1;
  bool running = false;
  Rng rng{0};
  Sequencer sequencer;
  TaskTracker tracker;
  Eigen::Vector4d prev_action = Eigen::Vector4d::Zero();
  int steps = 0;
  std::size_t manual_next = 0;
  explicit Slot(const Sequence& seq) : sequencer(seq) {}
};

}  // namespace

FlyResult fly_sequence(const Sequence& seq, const Policy& policy, const FlyOptions& opt) {
  if (seq.steps.empty()) throw SequenceError(seq.path + ": the sequence has no steps");
  if (opt.episodes < 1)
    throw std::invalid_argument("fly: episodes must be ≥ 1, got " + std::to_string(opt.episodes));
  if (opt.manual_stdin && opt.episodes != 1)
    throw std::invalid_argument(
        "fly: manual triggers from stdin fly one repetition in real time; use --episodes 1 "
        "or give the presses as a timestamp file");
  const auto wall0 = std::chrono::steady_clock::now();
  const physics::QuadParams nominal = physics::preset(seq.preset);
  const double dt = nominal.control.policy_dt_s;
  const TaskParams& tp = seq.task_params;
  const int n_steps_seq = int(seq.steps.size());
  // no run may outlast every step timing out in turn, plus the final hold
  double t_cap = seq.hold_last_s + 1.0;
  for (const auto& st : seq.steps) t_cap += step_timeout_s(st, tp);

  FlyResult res;
  res.episodes.resize(opt.episodes);
  const int B = std::min(opt.episodes, 512);
  physics::BatchSim sim(B, opt.threads, nominal);
  std::vector<Slot> slots;
  slots.reserve(B);
  for (int b = 0; b < B; ++b) slots.emplace_back(seq);
  Eigen::MatrixXf obs_m = Eigen::MatrixXf::Zero(obs::kActorDim, B);
  Eigen::MatrixXf act_m = Eigen::MatrixXf::Zero(obs::kActionDim, B);
  Eigen::Matrix4Xd phys = Eigen::Matrix4Xd::Zero(4, B);
  StdinPresses stdin_presses;

  const auto record = [&](Slot& sl, const physics::QuadState& s) {
    SequenceEpisode& ep = res.episodes[sl.episode];
    if (sl.episode >= opt.record_episodes) return;
    FlightSample f;
    f.t_s = sl.steps * dt;
    f.p_w = s.p_w;
    f.v_w = s.v_w;
    f.q_wb = s.q_wb;
    f.omega_b = s.omega_b;
    f.motor_thrust_n = s.motor_thrust_n;
    f.step = sl.sequencer.active();
    f.cmd = sl.tracker.command();
    f.p_des_w = sl.tracker.reference(s).p_des_w;
    ep.log.push_back(f);
  };
  const auto begin_step = [&](Slot& sl, int k, const physics::QuadState& s) {
    const SequenceStep& st = seq.steps[k];
    sl.tracker.begin(st.cmd, resolve_geometry(st, s), tp, s);
    SequenceEpisode& ep = res.episodes[sl.episode];
    ep.steps[k].reached = true;
    ep.steps[k].t_start_s = sl.steps * dt;
    ep.events.push_back({sl.steps * dt, k, s.p_w});
  };
  const auto end_step = [&](Slot& sl, int k, const physics::QuadState& s) {
    StepResult& r = res.episodes[sl.episode].steps[k];
    r.t_end_s = sl.steps * dt;
    r.error = sl.tracker.error(s);
    r.criterion = sl.tracker.success(s);
  };

  for (int first = 0; first < opt.episodes; first += B) {
    const int n = std::min(B, opt.episodes - first);
    for (int b = 0; b < B; ++b) {
      Slot& sl = slots[b];
      sl.running = b < n;
      if (!sl.running) {
        sl.episode = -1;
        continue;
      }
      sl.episode = first + b;
      SequenceEpisode& ep = res.episodes[sl.episode];
      ep.index = sl.episode;
      ep.steps.assign(n_steps_seq, StepResult{});
      sl.rng = Rng::stream(opt.seed, static_cast<std::uint64_t>(sl.episode));
      const physics::QuadParams params =
          opt.randomize ? physics::randomize(nominal, physics::DomainRandomization{},
                                             seq.randomize.physics_level, sl.rng)
                        : nominal;
      physics::QuadState s0;
      draw_sequence_start(seq, opt.randomize, params, sl.rng, s0);
      sim.reset(b, params, s0);
      sl.sequencer.reset();
      sl.steps = 0;
      sl.manual_next = 0;
      sl.prev_action = start_action(s0, params);
      begin_step(sl, 0, s0);
      record(sl, s0);
    }
    int active = n;
    while (active > 0) {
      // observe, act, map to physical actions (idle slots get zero thrust and are ignored)
      sim.parallel_for([&](int b0, int e0) {
        for (int b = b0; b < e0; ++b) {
          Slot& sl = slots[b];
          if (!sl.running) continue;
          const physics::QuadState& s = sim.state(b);
          const RelativeState rel = relative_state(s, sl.tracker.reference(s));
          write_actor_obs(rel, sl.prev_action, sl.tracker.command().task, sl.tracker.obs_scalar(),
                          obs_m.col(b).data());
        }
        policy.act(obs_m.middleCols(b0, e0 - b0), act_m.middleCols(b0, e0 - b0));
        for (int b = b0; b < e0; ++b) {
          Slot& sl = slots[b];
          if (!sl.running) {
            phys.col(b).setZero();
            continue;
          }
          sl.prev_action = act_m.col(b).cast<double>().cwiseMax(-1.0).cwiseMin(1.0);
          phys.col(b) = physical_action(sl.prev_action, sim.params(b));
        }
      });
      int presses = 0;
      if (opt.manual_stdin) {
        // one repetition in real time: wait for the wall clock, then take the presses
        const auto due = wall0 + std::chrono::duration<double>((slots[0].steps + 1) * dt);
        std::this_thread::sleep_until(due);
        presses = stdin_presses.poll_presses();
      }
      sim.step(phys);
      sim.parallel_for([&](int b0, int e0) {
        for (int b = b0; b < e0; ++b) {
          Slot& sl = slots[b];
          if (!sl.running) continue;
          SequenceEpisode& ep = res.episodes[sl.episode];
          ++sl.steps;
          const double t = sl.steps * dt;
          const physics::QuadState& s = sim.state(b);
          const ExitStatus status = sim.status(b);
          const int k = sl.sequencer.active();
          const auto finish = [&](bool success, ExitStatus exit, std::string reason) {
            end_step(sl, k, s);
            ep.success = success;
            ep.exit = exit;
            ep.phase = sl.sequencer.phase();
            ep.last_step = k;
            ep.t_end_s = t;
            ep.reason = std::move(reason);
            sl.running = false;
          };
          if (status == ExitStatus::nan) {
            // a non-finite state says nothing: no task update, no error
            ep.steps[k].t_end_s = t;
            ep.success = false;
            ep.exit = ExitStatus::nan;
            ep.last_step = k;
            ep.t_end_s = t;
            ep.reason = "non-finite state during steps[" + std::to_string(k) + "]";
            sl.running = false;
            continue;
          }
          sl.tracker.update(s);
          const bool complete = sl.tracker.complete(s);
          if (complete && !ep.steps[k].done) {
            ep.steps[k].done = true;
            ep.steps[k].time_to_done_s = t - ep.steps[k].t_start_s;
          }
          if (status != ExitStatus::running) {
            record(sl, s);
            finish(false, status,
                   std::string(to_string(status)) + " during steps[" + std::to_string(k) + "]");
            continue;
          }
          int events = 0;
          if (opt.manual_stdin) {
            events = presses;
          } else {
            while (sl.manual_next < opt.manual_times.size() &&
                   opt.manual_times[sl.manual_next] <= t + 1e-9) {
              ++events;
              ++sl.manual_next;
            }
          }
          const int next = sl.sequencer.update(t, complete, events);
          if (next >= 0) {
            end_step(sl, k, s);
            begin_step(sl, next, s);
          }
          record(sl, s);
          const Sequencer::Phase ph = sl.sequencer.phase();
          if (ph == Sequencer::Phase::finished) {
            const bool ok = sl.tracker.success(s);
            finish(ok, ok ? ExitStatus::success : ExitStatus::timeout,
                   ok ? "ok"
                      : "final " + std::string(to_string(seq.steps[k].cmd.task)) +
                            " criterion not met (" +
                            std::string(error_name(seq.steps[k].cmd.task)) + " = " +
                            std::to_string(sl.tracker.error(s)) + ")");
          } else if (ph == Sequencer::Phase::timed_out) {
            finish(false, ExitStatus::timeout,
                   "steps[" + std::to_string(k) + "] (" + seq.steps[k].name + ") timed out after " +
                       std::to_string(step_timeout_s(seq.steps[k], tp)) +
                       " s waiting for the next trigger");
          } else if (t >= t_cap) {
            finish(false, ExitStatus::timeout, "sequence time cap reached");
          }
        }
      });
      active = 0;
      for (int b = 0; b < B; ++b) active += slots[b].running ? 1 : 0;
    }
    for (int b = 0; b < n; ++b) res.env_steps += slots[b].steps;
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace gear::harness
