#include "app/omav_fc/trajectory_slot_table.hpp"

#include <exception>
#include <stdexcept>

#include "app/trajectory/trajectory_feasibility.hpp"
#include "app/trajectory/trajectory_file.hpp"

namespace omav::fc {

TrajectorySlotTable::TrajectorySlotTable(int n, const RigidBodyParams& body, const nmpc::NmpcParams& bounds)
    : body_(body), bounds_(bounds) {
  if (n < 1 || n > flight::TrajectorySlots::kMaxSlots)
    throw std::invalid_argument("trajectory slots: expected 1.." + std::to_string(flight::TrajectorySlots::kMaxSlots) +
                                ", got " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    traj_.push_back(std::make_unique<SampledTrajectory>());  // ~3.5 MB each, once
    files_.emplace_back();
    view_.slot[static_cast<std::size_t>(i)] = traj_.back().get();
  }
  view_.n = n;
}

const std::string& TrajectorySlotTable::file(std::int32_t slot) const noexcept {
  return (slot >= 0 && slot < view_.n) ? files_[static_cast<std::size_t>(slot)] : none_;
}

TrajectorySlotTable::Loaded TrajectorySlotTable::load(const std::string& file, std::uint32_t in_use,
                                                      std::int32_t avoid) {
  Loaded out;
  std::int32_t free_slot = -1;
  for (std::int32_t i = 0; i < view_.n; ++i)
    if ((in_use & flight::slot_bit(i)) == 0 && i != avoid) {
      free_slot = i;
      break;
    }
  if (free_slot < 0) {
    out.error = file + ": no free trajectory slot (" + std::to_string(view_.n) +
                " in use or on their way; operator.trajectory_slots)";
    return out;
  }
  try {
    const trajectory::TrajectoryTable table = trajectory::read_trajectory_file(file);
    SampledTrajectory& t = *traj_[static_cast<std::size_t>(free_slot)];
    files_[static_cast<std::size_t>(free_slot)].clear();
    trajectory::assign_table(table, t);
    trajectory::check_feasible(table, t, body_, bounds_);
    files_[static_cast<std::size_t>(free_slot)] = file;
    out.slot = free_slot;
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace omav::fc
