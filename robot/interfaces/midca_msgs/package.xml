<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>midca_msgs</name>
  <version>0.1.0</version>
  <description>
    What midca's agent and its robot say to each other over ROS 2: the Skill
    action (a skill for the arm, its progress and its outcome) and ObjectsSeen
    (the objects the robot sees, and what each hand holds).
  </description>
  <!-- catkin_pkg wants a dotted domain in the address -->
  <maintainer email="midca@localhost.localdomain">midca</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
