#include "app/compose/controller_factory.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace omav::flight {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

TEST(ControllerFactory, BestControllerIsTheDefaultAndEveryNameBuilds) {
  const config::YamlNode root = config::YamlNode::load_file(kConfig);
  const config::VehicleConfig v = config::parse_vehicle(root);
  const auto names = controller_names();
  ASSERT_EQ(names.front(), default_controller_name());
  EXPECT_EQ(default_controller_name(), "nmpc-ekf");
  for (const auto& n : names) {
    ControllerStack s = make_controller(n, {root, v});
    ASSERT_NE(s.controller, nullptr) << n;
    EXPECT_EQ(s.name, n);
    // Only the EKF variant carries an observer.
    EXPECT_EQ(s.observer != nullptr, n == "nmpc-ekf") << n;
  }
}

TEST(ControllerFactory, UnknownNameListsTheChoices) {
  const config::YamlNode root = config::YamlNode::load_file(kConfig);
  const config::VehicleConfig v = config::parse_vehicle(root);
  try {
    make_controller("lqr", {root, v});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nmpc-ekf|nmpc|pd"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace omav::flight
