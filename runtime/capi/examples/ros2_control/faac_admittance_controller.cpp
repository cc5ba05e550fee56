// Where libfaac's calls sit in a ros2_control controller (a sketch to adapt, not a package).
//
// NOT BUILT HERE: it needs ROS 2 (rclcpp, controller_interface, hardware_interface, pluginlib,
// realtime_tools), which the FAAC machines and CI do not have. Only faac.h's C++ compatibility is
// checked (.ci/steps/c_api.sh compiles the header as C++17). docs/c-api.md, "From C++ and
// ros2_control", explains the choices below.
//
// The controller reads a wrist force/torque sensor and the tool pose from state interfaces, gets
// the desired force F_d and the reference x_r from a topic through a real-time buffer, and writes
// the command position x_c to Cartesian position command interfaces (a hardware interface or a
// downstream Cartesian controller turns them into joint motion: the paper's inner position loop).
//
// Real-time rules kept in update(): no allocation (faac_controller_step and _state allocate
// nothing), no lock but the real-time buffer's, no logging on the hot path.

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "controller_interface/controller_interface.hpp"
#include "geometry_msgs/msg/wrench_stamped.hpp"
#include "pluginlib/class_list_macros.hpp"
#include "rclcpp/rclcpp.hpp"
#include "realtime_tools/realtime_buffer.h"

#include "faac.h"  // runtime/capi/include; link libfaac.a (-lm -lpthread -ldl) or libfaac.so

namespace faac_ros2 {

using controller_interface::CallbackReturn;
using controller_interface::InterfaceConfiguration;
using controller_interface::return_type;

// The force command and the reference, as the reference topic delivers them (world frame, SI).
struct Reference {
  std::array<double, 3> f_d{0.0, 0.0, 0.0};  // zero: free motion, the controller tracks x_r
  std::array<double, 3> x_r{0.0, 0.0, 0.0};
  bool valid = false;
};

// Column-major rotation matrix (faac.h's r_ee layout: columns are the tool's x, y, z axes in the
// world frame) from a unit quaternion.
static std::array<double, 9> rotation_from_quaternion(double x, double y, double z, double w) {
  return {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
          2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
          2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
}

class FaacAdmittanceController : public controller_interface::ControllerInterface {
 public:
  ~FaacAdmittanceController() override { faac_controller_free(ctl_); }  // null is fine

  CallbackReturn on_init() override {
    auto_declare<std::string>("variant", "faac");            // faac_variant_name lists them
    auto_declare<std::string>("ft_sensor", "tcp_fts_sensor");
    auto_declare<std::string>("tcp", "tcp");
    return CallbackReturn::SUCCESS;
  }

  // Force x/y/z, then pose x/y/z and orientation x/y/z/w, in this order (update() reads by index).
  InterfaceConfiguration state_interface_configuration() const override {
    const auto fts = get_node()->get_parameter("ft_sensor").as_string();
    const auto tcp = get_node()->get_parameter("tcp").as_string();
    std::vector<std::string> names;
    for (const char *a : {"force.x", "force.y", "force.z"}) names.push_back(fts + "/" + a);
    for (const char *a : {"position.x", "position.y", "position.z"}) names.push_back(tcp + "/" + a);
    for (const char *a : {"orientation.x", "orientation.y", "orientation.z", "orientation.w"})
      names.push_back(tcp + "/" + a);
    return {controller_interface::interface_configuration_type::INDIVIDUAL, names};
  }

  InterfaceConfiguration command_interface_configuration() const override {
    const auto tcp = get_node()->get_parameter("tcp").as_string();
    return {controller_interface::interface_configuration_type::INDIVIDUAL,
            {tcp + "/position.x", tcp + "/position.y", tcp + "/position.z"}};
  }

  // Not real-time: create the controller (it allocates here) and check the loop rate.
  CallbackReturn on_configure(const rclcpp_lifecycle::State &) override {
    const auto variant = get_node()->get_parameter("variant").as_string();
    const double zero[3] = {0, 0, 0};
    const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    uint32_t abi = 0;
    if (faac_abi_version(&abi) != FAAC_STATUS_OK || abi != FAAC_ABI_VERSION) {
      RCLCPP_ERROR(get_node()->get_logger(), "libfaac ABI %u, header %u", abi, FAAC_ABI_VERSION);
      return CallbackReturn::ERROR;
    }
    FaacStatus s = faac_controller_new(variant.c_str(), zero, identity, &ctl_);
    if (s != FAAC_STATUS_OK) {
      RCLCPP_ERROR(get_node()->get_logger(), "faac variant '%s': %s", variant.c_str(), faac_status_message(s));
      return CallbackReturn::ERROR;
    }
    // The controller is discretised at its variant's sample time (faac: 2 ms, faac_cb3: 8 ms):
    // the controller manager must call update() at exactly that rate.
    double ts = 0;
    faac_controller_sample_time(ctl_, &ts);
    if (get_update_rate() == 0 || std::abs(1.0 / get_update_rate() - ts) > 1e-9) {
      RCLCPP_ERROR(get_node()->get_logger(), "update_rate must be %.0f Hz for variant '%s'", 1.0 / ts,
                   variant.c_str());
      return CallbackReturn::ERROR;
    }
    reference_sub_ = get_node()->create_subscription<geometry_msgs::msg::WrenchStamped>(
        "~/reference", rclcpp::SystemDefaultsQoS(), [this](const geometry_msgs::msg::WrenchStamped &m) {
          // A real package would carry x_r in its own message; this sketch holds x_r where it was
          // at activation and takes only F_d from the topic.
          Reference r = *reference_.readFromNonRT();
          r.f_d = {m.wrench.force.x, m.wrench.force.y, m.wrench.force.z};
          r.valid = true;
          reference_.writeFromNonRT(r);
        });
    return CallbackReturn::SUCCESS;
  }

  // Not real-time: start at rest where the tool is (reset allocates: it belongs here).
  CallbackReturn on_activate(const rclcpp_lifecycle::State &) override {
    read_state();
    Reference r;
    r.x_r = {x_[0], x_[1], x_[2]};
    r.valid = true;
    reference_.writeFromNonRT(r);
    FaacStatus s = faac_controller_reset(ctl_, x_, r_ee_.data());
    if (s != FAAC_STATUS_OK) {
      RCLCPP_ERROR(get_node()->get_logger(), "faac reset: %s", faac_status_message(s));
      return CallbackReturn::ERROR;
    }
    return CallbackReturn::SUCCESS;
  }

  // Real-time: one FAAC step per control period.
  return_type update(const rclcpp::Time &, const rclcpp::Duration &) override {
    read_state();
    const Reference *ref = reference_.readFromRT();
    double x_c[3];
    FaacStatus s = faac_controller_step(ctl_, f_ext_, x_, ref->f_d.data(), ref->x_r.data(), r_ee_.data(), x_c);
    if (s == FAAC_STATUS_NON_FINITE_INPUT) {
      // A NaN reading: x_c holds the previous command and nothing else moved. Send it; a
      // safety layer downstream decides whether repeated bad readings stop the arm.
    } else if (s != FAAC_STATUS_OK) {
      return return_type::ERROR;  // the controller manager deactivates the controller
    }
    for (size_t i = 0; i < 3; ++i) command_interfaces_[i].set_value(x_c[i]);
    // Adapted parameters for a real-time publisher, if wanted (also allocation-free):
    //   FaacState st; faac_controller_state(ctl_, &st);  // st.lambda_m3, st.tank, st.beta_f, ...
    return return_type::OK;
  }

 private:
  void read_state() {
    for (size_t i = 0; i < 3; ++i) f_ext_[i] = state_interfaces_[i].get_value();
    for (size_t i = 0; i < 3; ++i) x_[i] = state_interfaces_[3 + i].get_value();
    r_ee_ = rotation_from_quaternion(state_interfaces_[6].get_value(), state_interfaces_[7].get_value(),
                                     state_interfaces_[8].get_value(), state_interfaces_[9].get_value());
  }

  FaacController *ctl_ = nullptr;
  double f_ext_[3] = {0, 0, 0};  // the sensor's force on the tool, world frame (rotate if needed)
  double x_[3] = {0, 0, 0};
  std::array<double, 9> r_ee_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  realtime_tools::RealtimeBuffer<Reference> reference_;
  rclcpp::Subscription<geometry_msgs::msg::WrenchStamped>::SharedPtr reference_sub_;
};

}  // namespace faac_ros2

PLUGINLIB_EXPORT_CLASS(faac_ros2::FaacAdmittanceController, controller_interface::ControllerInterface)
