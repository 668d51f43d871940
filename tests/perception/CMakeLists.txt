# cloud.hpp exposes pcl::PointCloud, so tests including it find PCL themselves. Tests that need
# simulated frames link skinaid::sim (the renderer lives there, above perception).
find_package(PCL 1.12 REQUIRED COMPONENTS common filters)

skinaid_test(test_perception_camera SOURCES test_camera.cpp LIBS skinaid::perception)
skinaid_test(test_perception_cloud SOURCES test_cloud.cpp LIBS skinaid::sim ${PCL_LIBRARIES})
target_include_directories(test_perception_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_perception_cloud PRIVATE ${PCL_DEFINITIONS})
skinaid_test(test_perception_self_filter SOURCES test_self_filter.cpp LIBS skinaid::sim ${PCL_LIBRARIES})
target_include_directories(test_perception_self_filter SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_perception_self_filter PRIVATE ${PCL_DEFINITIONS})

# Occupancy grid, distance field and .bt export; OctoMap reads the exported file back.
find_package(octomap REQUIRED)
skinaid_test(test_perception_occupancy SOURCES test_occupancy.cpp
             LIBS skinaid::sim ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(test_perception_occupancy SYSTEM PRIVATE ${PCL_INCLUDE_DIRS}
                                                                    ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(test_perception_occupancy PRIVATE ${PCL_DEFINITIONS})

# Depth mapper and depth proximity on simulated frames (renderer from skinaid::sim).
skinaid_test(test_perception_depth_proximity SOURCES test_depth_proximity.cpp
             LIBS skinaid::sim ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(test_perception_depth_proximity SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_perception_depth_proximity PRIVATE ${PCL_DEFINITIONS})
