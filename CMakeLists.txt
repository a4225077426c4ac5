cmake_minimum_required(VERSION 3.0.2)
project(p3dx_sokoban)

find_package(catkin REQUIRED COMPONENTS
  rospy std_msgs geometry_msgs nav_msgs sensor_msgs visualization_msgs message_generation)

catkin_python_setup()

# MotorState, BatteryState and SonarArray mirror p2os_msgs field for field (same MD5 sums),
# so a real p2os_driver and our nodes can talk to each other.
add_message_files(FILES
  MotorState.msg
  BatteryState.msg
  SonarArray.msg
  SensorsData.msg
  SimObject.msg
  GroundTruth.msg
  JointPush.msg
  RobotConfig.msg
  OdometryScales.msg
)
generate_messages(DEPENDENCIES std_msgs nav_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS rospy std_msgs geometry_msgs nav_msgs sensor_msgs visualization_msgs
  message_runtime)

file(GLOB NODE_SCRIPTS ${PROJECT_SOURCE_DIR}/nodes/*)
if(NODE_SCRIPTS)
  catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(DIRECTORY launch domains msg rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(T ${ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
