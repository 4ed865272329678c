#pragma once
// `vehicle:` section → the controller's rigid-body model, platform geometry, wrench limits.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/allocation/allocator.hpp"
#include "core/allocation/platform_geometry.hpp"
#include "core/control/wrench_limits.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::config {

struct VehicleConfig {
  RigidBodyParams body;
  PlatformGeometry geometry;
  WrenchLimits limits;
  /// `vehicle.allocation` (optional: the pseudo-inverse). min_power.period_s is set by the
  /// binary from its allocation rate.
  AllocationParams allocation;
};

/// Parses and validates: positive mass, symmetric positive-definite inertia, a geometry
/// whose allocation matrix has rank 6, rotor limits with min ≤ max. Throws ConfigError.
VehicleConfig parse_vehicle(const YamlNode& root);
/// The keys of `vehicle:` (config_keys.hpp), declared next to the parser.
KeyField vehicle_keys();

}  // namespace omav::config
