skinaid_test(test_arm_simulated_arm SOURCES test_simulated_arm.cpp LIBS skinaid::arm)
skinaid_test(test_arm_aided_robot SOURCES test_aided_robot.cpp LIBS skinaid::arm)
skinaid_test(test_arm_visp_eigen SOURCES test_visp_eigen.cpp LIBS skinaid::arm)
skinaid_test(test_arm_aided_in_scene SOURCES test_aided_in_scene.cpp LIBS skinaid::vision)
