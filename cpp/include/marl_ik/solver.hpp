#pragma once
/// \file solver.hpp
/// The multi-agent Sarsa(lambda) IK solver: one agent per unlocked joint, one
/// global reward, reward-guided restarts; below the paper's radius (or with
/// SolverConfig::mode = Precise) the precise pipeline.

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/experience.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/task.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik {

/// The outcome of a solve.
enum class Status {
  Converged,   ///< a greedy episode reached the goal: the learnt policy solves the target
  Reached,     ///< the goal was reached, but no greedy episode reached it within the budget
  NotReached,  ///< the budget ran out before the tip entered the target radius
  Diverged,    ///< the weights blew up (TD error non-finite or above divergence_limit)
  OutOfReach,  ///< the target is farther from the first joint than Robot::reach(): no pose reaches it.
               ///< With a proven reach (not Robot::reach_estimated()) and a target beyond reach +
               ///< target_radius this is decided before learning: 0 episodes and attempts, q = rest.
  TimeLimit,   ///< config.max_seconds ran out before convergence
  Interrupted, ///< the caller's stop flag was set
};

std::string to_string(Status status);

/// One episode of a solve.
struct EpisodeRecord {
  double accumulated_reward = 0.0;  ///< sum of the rewards of the episode
  double best_reward = 0.0;         ///< best reward of any step so far in the solve (0 once the goal is hit)
  int steps = 0;                    ///< actions taken in the episode
  double epsilon = 0.0;             ///< exploration rate at the start of the episode
  bool reached_goal = false;        ///< the episode ended in the goal
  int attempt = 0;                  ///< which attempt of the solve (config.attempts) it belongs to
};

/// What a solve returns. q is the best configuration found: the one that reached
/// the goal, or the closest one.
struct SolveResult {
  Status status = Status::NotReached;
  Eigen::VectorXd q;                                     ///< [rad], size n_joints
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< tip at q [m]
  Eigen::Vector3d target = Eigen::Vector3d::Zero();     ///< [m]
  double error = 0.0;          ///< |position - target| [m]; under sensor noise the estimate from the
                               ///< observations of q (their mean, bias-corrected; docs/sensing.md)
  double error_sd = 0.0;       ///< [m] standard error of `error`: sensor_noise / sqrt(observations_of_final); 0 if exact
  int observations_of_final = 1;  ///< observations of q behind position and error (1 when measurements are exact)
  long long lost_measurements = 0;  ///< sensor noise: fk calls that returned NaN, retried (counted in fk_evaluations)
  std::string reason;          ///< why a noisy solve is not reached although it got close (empty otherwise)
  bool reached = false;        ///< error <= target_radius (and angle_error <= orientation_tolerance); under
                               ///< sensor noise: repeated observations confirmed it at config.confidence
  bool oriented = false;       ///< the target was a pose or a direction (angle_error and rotation hold)
  double angle_error = 0.0;    ///< oriented targets: the orientation error at q [rad]; 0 for positions
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< oriented targets: the tip's rotation at q
  int episodes = 0;            ///< episodes run over all attempts: with one attempt and
                               ///< stop_on_convergence, the episodes to convergence when Converged
  long long actions = 0;       ///< actions taken over all episodes
  long long fk_evaluations = 0;  ///< forward kinematics calls
  int goal_hits = 0;           ///< episodes that ended in the goal
  int attempts = 1;            ///< attempts made (config.attempts is the most; 0 if refused as OutOfReach)
  double joint_travel = 0.0;   ///< sum over every motion of |dq|_1 [rad or m]: learning steps, returns
                               ///< to the best pose, probes and finish steps (the cost on real hardware)
  int stages = 0;              ///< learning stages run (1 in the paper's mode; see SolverConfig::mode)
  double target_distance = 0.0;  ///< |target - first joint origin| [m]
  double reach = 0.0;          ///< Robot::reach() [m]: a target_distance above it is out of reach
  double seconds = 0.0;        ///< wall time of the solve [s]
  std::vector<EpisodeRecord> history;  ///< one record per episode
};

/// Solves position IK for one robot and config. Immutable after construction
/// and safe to share between threads: each solve owns its learner state and
/// its own RNG seeded by `seed`, so a seed always gives the same result. The
/// learner state's memory is kept in a pool between solves (reset to zero before
/// each one): at most max_idle_learners() of them; the learners of solves beyond
/// that (many threads calling solve at once) are freed when those solves end.
class Solver {
 public:
  /// Validates the config against the robot (throws std::invalid_argument) and
  /// builds the tile coder, estimating ranges when config.ranges == Estimate. Refuses
  /// learners of more than kMaxLearnerBytes per solve, naming the joints and features.
  Solver(Robot robot, SolverConfig config);
  /// Copies hold their own experience (a copy of this one's).
  Solver(const Solver& other);
  Solver& operator=(const Solver& other);
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  ~Solver();

  /// Solves for target [m], size 3, or size 2 (x, y) for planar arms. If `stop`
  /// is given and becomes true (from another thread), the solve ends within a
  /// few hundred steps with status Interrupted.
  SolveResult solve(const Eigen::VectorXd& target, uint64_t seed = 0,
                    const std::atomic<bool>* stop = nullptr) const;
  /// Solves for a target of any kind: a position, a pose (target.rotation) or a position
  /// with a tool direction (target.direction), checked as check_target does. Oriented
  /// targets need an arm with frames (Robot::has_orientation) and are reached within
  /// target_radius and orientation_tolerance.
  SolveResult solve(const Target& target, uint64_t seed = 0, const std::atomic<bool>* stop = nullptr) const;
  /// Solves row i of targets (shape N x 3, or N x 2 for planar arms) with seed + i
  /// on workers(threads, N) threads. Equal to solving them one by one.
  /// A set `stop` flag ends the running solves and skips the rest (Interrupted).
  /// Throws std::runtime_error naming the thread counts if a worker thread cannot be
  /// started (the started ones finish their current target and are joined first).
  std::vector<SolveResult> solve_many(const Eigen::MatrixXd& targets, uint64_t seed = 0,
                                      int threads = 0,
                                      const std::atomic<bool>* stop = nullptr) const;
  /// The same for targets of any kind; errors name "targets[i]".
  std::vector<SolveResult> solve_many(const std::vector<Target>& targets, uint64_t seed = 0, int threads = 0,
                                      const std::atomic<bool>* stop = nullptr) const;
  /// The worker threads solve_many uses for n_targets targets when asked for `threads`:
  /// `threads` (0: cores()) capped at cores(), since solves are CPU-bound and each worker
  /// holds a learner (learner_bytes()), then at n_targets (at least 1); 1 if the robot's
  /// model is not concurrent. Throws std::invalid_argument for threads < 0.
  int workers(int threads, int n_targets) const;
  /// std::thread::hardware_concurrency(), at least 1.
  static int cores();
  /// The most idle learners the pool keeps between solves: cores().
  static std::size_t max_idle_learners();
  /// Learners in the pool now, for the next solves (at most max_idle_learners()).
  std::size_t idle_learners() const;

  /// Solves the targets (rows of an N x 3 or N x 2 matrix) in order, as one arm
  /// would, with what was learnt carried from one target to the next: the arm
  /// starts each target where the last one left it; it may first move to the pose
  /// that reached the solved target nearest to the new one; the finish's Jacobian
  /// estimate and the learners' weights are kept; every target runs the precise
  /// pipeline (even at the paper's 8 mm) unless config.mode is paper (then the paper's
  /// single stage, from where the arm is). Target i uses seed + i. The experience
  /// persists across calls (forget() clears it; save() keeps it). Not for two
  /// threads at once: calls on one solver run one after the other. A callback of the
  /// sequence (an fk) that calls solve_sequence, experience(), forget(), save(), to_json(),
  /// experience_json(), load_experience() or the copy constructor of this solver gets
  /// std::runtime_error naming the busy solver (check_not_inside_sequence) instead of a
  /// deadlock; other threads wait for the sequence to end.
  std::vector<SolveResult> solve_sequence(const Eigen::MatrixXd& targets, uint64_t seed = 0,
                                          const std::atomic<bool>* stop = nullptr);
  /// The same for targets of any kind. The memory and the learnt model hold positions:
  /// oriented targets start where the arm is and use neither.
  std::vector<SolveResult> solve_sequence(const std::vector<Target>& targets, uint64_t seed = 0,
                                          const std::atomic<bool>* stop = nullptr);
  /// Throws std::runtime_error "the Solver of robot 'NAME' is busy: its solve_sequence is
  /// running, and this call (CALL) came from inside it" if the calling thread is running this
  /// solver's solve_sequence (a callback re-entering it); else nothing. For bindings that
  /// hand a call to another thread.
  void check_not_inside_sequence(const std::string& call) const;
  /// A copy of what solve_sequence has learnt so far.
  Experience experience() const;
  /// Forgets it: the next sequence starts at the rest pose with fresh learners.
  void forget();
  /// Writes the solver to `path` (JSON): its robot by content (the URDF text, the
  /// parameters, limits, rest, locks), its config and what solve_sequence has learnt,
  /// so that a lab trains once on its arm and reuses it. The path is handled as
  /// OutputFile (output_file.hpp) does: an existing file is replaced at once (never
  /// half-written, keeping its permissions), a symlink's target is replaced, a device or
  /// FIFO written through. Throws std::invalid_argument for an empty path, a robot
  /// without content (a Python function) or a text beyond kMaxFileBytes, and FileError
  /// (errors.hpp) with the system's reason if the file cannot be written.
  void save(const std::string& path) const;
  /// The solver save() wrote: solve_sequence carries on from its experience exactly as
  /// the saved solver would. Reads at most kMaxFileBytes, and stops at the first bytes
  /// that cannot begin a solver file. Throws FileNotFoundError, IsADirectoryError,
  /// FileError (errno EINTR: a signal came while it waited, e.g. on a FIFO), or
  /// std::invalid_argument naming the file and the field that is wrong (in valid UTF-8:
  /// other bytes quoted as \xNN).
  static Solver load(const std::string& path);
  /// The most bytes of learner state one solve may allocate: 1 GiB (Baxter's: 7 MB).
  static constexpr std::size_t kMaxLearnerBytes = std::size_t{1} << 30;
  /// The most bytes of a solver file: 512 MiB (a Baxter solver takes about 500 bytes per
  /// remembered observation: 100 MB at the default memory_capacity, 250 MB at its largest).
  static constexpr std::size_t kMaxFileBytes = std::size_t{512} << 20;
  /// The text save() writes, and back (`source` names it in messages).
  std::string to_json() const;
  static Solver from_json(const std::string& text, const std::string& source = "solver");
  /// What solve_sequence has learnt as JSON ("null" if nothing), and back: for copies
  /// of a solver whose robot has no content (pickling a Python function's arm).
  std::string experience_json() const;
  void load_experience(const std::string& text, const std::string& source = "experience");

  /// The target as a 3-vector [m]: checks that it is finite, of size 3 (or 2 for a
  /// planar arm, whose z must be 0). Errors name `name`, e.g. "targets[4]".
  Eigen::Vector3d check_target(const Eigen::VectorXd& target, const std::string& name) const;
  /// A target of any kind, checked: its position as above, a rotation as check_rotation,
  /// a direction as check_direction (normalised), not both; errors name `name`.
  Target check_target(const Target& target, const std::string& name) const;
  /// The task of one solve of `target` (checked) with this config's radius and tolerances.
  Task task(const Target& target) const;

  const Robot& robot() const { return robot_; }
  const SolverConfig& config() const { return config_; }
  const TileCoder& tile_coder() const { return coder_; }
  /// Bytes of learner state (weights, trace slots) that one solve allocates.
  std::size_t learner_bytes() const;
  /// FK evaluations building this solver made (the tile coder's estimated ranges:
  /// kRangeSamples + 1 when config.ranges == Estimate and its solves can run learners,
  /// SolverConfig::runs_learners; else 0). The robot's own are Robot::setup_evaluations.
  long long setup_evaluations() const { return setup_evaluations_; }
  /// The FK samples behind estimated tile-coder ranges.
  static constexpr int kRangeSamples = 4096;

 private:
  using Clock = std::chrono::steady_clock;
  struct Workspace;      // the mutable learner state of one solve (solver_internal.hpp)
  struct WorkspacePool;  // idle workspaces, reused by later solves
  class Lease;           // a workspace borrowed from the pool
  struct Begin;          // where an attempt starts and what it keeps (solve_sequence)
  struct Sequence;       // the experience of solve_sequence and its workspace
  static Solver from_document(const std::string& text, const std::string& source);
  /// An empty experience for this robot and config (memory, surrogate).
  Experience fresh_experience() const;
  SolveResult run(const Task& task, uint64_t seed, Workspace& ws, const std::atomic<bool>* stop,
                  const Begin& begin) const;
  /// Solves the checked rows of a matrix or list of targets (solve_many's work).
  std::vector<SolveResult> solve_checked(const std::vector<Task>& tasks, uint64_t seed, int threads,
                                         const std::atomic<bool>* stop) const;
  /// solve_sequence's work on checked targets.
  std::vector<SolveResult> sequence_of(const std::vector<Task>& tasks, uint64_t seed, const std::atomic<bool>* stop);
  /// One attempt seeded `seed`: the paper's single stage or the precise pipeline (as
  /// config.mode chooses; cpp/src/precise.hpp); `start` is when the solve began.
  SolveResult run_attempt(const Task& task, uint64_t seed, Workspace& ws, const std::atomic<bool>* stop,
                          Clock::time_point start, const Begin& begin) const;

  Robot robot_;
  SolverConfig config_;
  long long setup_evaluations_ = 0;  // declared before coder_, which counts into it
  TileCoder coder_;
  std::shared_ptr<WorkspacePool> pool_;  // shared by copies: their workspaces fit either
  std::unique_ptr<Sequence> sequence_;    // created by the first solve_sequence
};

}  // namespace marl_ik
