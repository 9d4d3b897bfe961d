# The plant model (tools/plant/): physics, IMU model and scenarios, deterministic, on the host.
set(plant_scenarios ${CMAKE_SOURCE_DIR}/tools/emulator/scenarios)

qrecover_add_gtest(plant_rigid_body_test SOURCES RigidBodyTest.cpp LIBS qrecover_plant LABELS unit)
qrecover_add_gtest(plant_motor_battery_test SOURCES MotorBatteryTest.cpp LIBS qrecover_plant LABELS unit)
qrecover_add_gtest(plant_contact_test SOURCES ContactTest.cpp LIBS qrecover_plant LABELS unit)
qrecover_add_gtest(plant_vehicle_errors_test SOURCES VehicleErrorsTest.cpp LIBS qrecover_plant LABELS unit)
qrecover_add_gtest(plant_drag_test SOURCES DragTest.cpp LIBS qrecover_plant LABELS unit)
qrecover_add_gtest(plant_imu_test SOURCES ImuModelTest.cpp LIBS qrecover_plant LABELS unit)
target_compile_definitions(plant_imu_test PRIVATE QRECOVER_SCENARIO_DIR="${plant_scenarios}")
qrecover_add_gtest(plant_scenario_test SOURCES ScenarioTest.cpp LIBS qrecover_plant LABELS unit)
target_compile_definitions(plant_scenario_test PRIVATE QRECOVER_SCENARIO_DIR="${plant_scenarios}")
# Allocation-free stepping: a binary of its own (the counter replaces operator new for it).
qrecover_add_gtest(plant_alloc_test SOURCES PlantAllocTest.cpp LIBS qrecover_plant qrecover_alloc_counter LABELS unit)
target_compile_definitions(plant_alloc_test PRIVATE QRECOVER_SCENARIO_DIR="${plant_scenarios}")
