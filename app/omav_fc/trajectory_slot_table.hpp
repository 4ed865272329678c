#pragma once
// The trajectories omav_fc can be told to `track FILE` (issue 12): a fixed table of
// SampledTrajectory objects (3.5 MB each, core/reference/sampled_trajectory.hpp) allocated
// by the constructor at start-up, and the flight step's read-only view of them
// (flight::TrajectorySlots). Loading is the operator thread's job, outside the real-time
// threads: read and check the file (app/trajectory/trajectory_file.hpp), fill a free slot,
// check dynamic feasibility against the NMPC bounds (trajectory_feasibility.hpp, as for
// --trajectory). A slot is free when the flight step does not report it in use
// (AllocationStatus::slots_in_use, passed in) and it is not the one last handed to the flight
// step (a command still on its way). Operator thread only (one writer); the flight step reads
// a slot only after a command naming it passed the lock-free queue (release/acquire).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/flight/trajectory_slots.hpp"
#include "app/trajectory/trajectory_file.hpp"
#include "core/model/rigid_body.hpp"
#include "core/nmpc/nmpc_params.hpp"

namespace omav::fc {

class TrajectorySlotTable {
 public:
  /// Start-up: n (1 .. TrajectorySlots::kMaxSlots) trajectories, 3.5 MB each.
  TrajectorySlotTable(int n, const RigidBodyParams& body, const nmpc::NmpcParams& bounds);

  const flight::TrajectorySlots& slots() const noexcept { return view_; }
  int size() const noexcept { return view_.n; }

  struct Loaded {
    std::int32_t slot{-1};  // -1: refused, see error
    std::string error;      // "FILE:LINE: reason" (the trajectory file's own error text)
  };
  /// Loads `file` into a slot not in `in_use` (bit per slot) and not `avoid`. Never throws.
  Loaded load(const std::string& file, std::uint32_t in_use, std::int32_t avoid);
  /// The same for a trajectory that came as samples (a ROS 2 MultiDOFJointTrajectory, converted
  /// by drivers/dds): `name` (the topic) stands for the file in messages, a sample's index for
  /// its line. The same checks (assign, dynamic feasibility). Never throws.
  Loaded load_samples(const std::string& name, const TrajectorySample* samples, std::size_t n, SampleColumns columns,
                      std::uint32_t in_use, std::int32_t avoid);
  /// The file last loaded into `slot` ("" none).
  const std::string& file(std::int32_t slot) const noexcept;

 private:
  std::int32_t free_slot(std::uint32_t in_use, std::int32_t avoid) const noexcept;
  Loaded fill(std::int32_t slot, const std::string& name, const std::function<trajectory::TrajectoryTable()>& table);
  std::vector<std::unique_ptr<SampledTrajectory>> traj_;
  std::vector<std::string> files_;
  flight::TrajectorySlots view_;
  RigidBodyParams body_;
  nmpc::NmpcParams bounds_;
  std::string none_;
};

}  // namespace omav::fc
