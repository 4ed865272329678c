#include "app/omav_fc/trajectory_slot_table.hpp"

#include <exception>
#include <stdexcept>

#include "app/trajectory/trajectory_feasibility.hpp"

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

std::int32_t TrajectorySlotTable::free_slot(std::uint32_t in_use, std::int32_t avoid) const noexcept {
  for (std::int32_t i = 0; i < view_.n; ++i)
    if ((in_use & flight::slot_bit(i)) == 0 && i != avoid) return i;
  return -1;
}

TrajectorySlotTable::Loaded TrajectorySlotTable::fill(std::int32_t slot, const std::string& name,
                                                      const std::function<trajectory::TrajectoryTable()>& make_table) {
  Loaded out;
  if (slot < 0) {
    out.error = name + ": no free trajectory slot (" + std::to_string(view_.n) +
                " in use or on their way; operator.trajectory_slots)";
    return out;
  }
  try {
    const trajectory::TrajectoryTable table = make_table();
    SampledTrajectory& t = *traj_[static_cast<std::size_t>(slot)];
    files_[static_cast<std::size_t>(slot)].clear();
    trajectory::assign_table(table, t);
    trajectory::check_feasible(table, t, body_, bounds_);
    files_[static_cast<std::size_t>(slot)] = name;
    out.slot = slot;
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

TrajectorySlotTable::Loaded TrajectorySlotTable::load(const std::string& file, std::uint32_t in_use,
                                                      std::int32_t avoid) {
  return fill(free_slot(in_use, avoid), file, [&] { return trajectory::read_trajectory_file(file); });
}

TrajectorySlotTable::Loaded TrajectorySlotTable::load_samples(const std::string& name, const TrajectorySample* samples,
                                                              std::size_t n, SampleColumns columns,
                                                              std::uint32_t in_use, std::int32_t avoid) {
  return fill(free_slot(in_use, avoid), name, [&] {
    trajectory::TrajectoryTable t;
    t.file = name;
    t.samples.assign(samples, samples + n);
    t.lines.resize(n);
    for (std::size_t i = 0; i < n; ++i) t.lines[i] = static_cast<int>(i);  // "line" = point index
    t.columns = columns;
    return t;
  });
}

}  // namespace omav::fc
