<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>baxter_core_msgs</name>
  <version>0.1.0</version>
  <description>
    Baxter's arm command, JointCommand, with Rethink Robotics' field names and
    modes, so that midca's simulated Baxter is commanded as the real one is.
    Only this one message of Rethink's package is defined here.
  </description>
  <!-- catkin_pkg wants a dotted domain in the address -->
  <maintainer email="midca@localhost.localdomain">midca</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
