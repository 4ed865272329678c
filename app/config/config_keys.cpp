#include "app/config/config_keys.hpp"

#include "app/config/can_config.hpp"
#include "app/config/dds_config.hpp"
#include "app/config/ekf_config.hpp"
#include "app/config/flight_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/operator_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"

namespace omav::config {

const KeySchema& config_keys() {
  static const KeySchema schema = keys::mapping({vehicle_keys(), pd_keys(), sim_keys(), scenario_keys(),
                                                 runtime_keys(), can_keys(), ekf_keys(), nmpc_keys(),
                                                 operator_keys(), flight_keys(), dds_keys()});
  return schema;
}

}  // namespace omav::config
