# The plant model shared by the emulator qrecover-emu and the in-process tests: rigid body,
# motors, battery, bumper contacts, drag, the IMU model and its sample clock, prescribed motions,
# ground-truth CSV and the scenario files. Never linked into the daemon.
add_library(qrecover_plant STATIC
  Battery.cpp
  Contact.cpp
  Drag.cpp
  GroundTruthCsv.cpp
  ImuModel.cpp
  ImuSampler.cpp
  Motor.cpp
  PrescribedMotion.cpp
  Quadrotor.cpp
  RigidBody.cpp
  SampleClock.cpp
  Scenario.cpp
  ScenarioPlant.cpp
  Scene.cpp)
qrecover_target_defaults(qrecover_plant)
target_link_libraries(qrecover_plant PUBLIC Eigen3::Eigen
  PRIVATE qrecover_config tomlplusplus::tomlplusplus)
