# Tests of the OpenNI2 depth driver (issue 6), only when SKINAID_WITH_OPENNI2 is ON. Included from
# tests/hw/CMakeLists.txt. No camera needed: a test-only OpenNI2 device driver (sim_driver.cpp,
# built on Driver/OniDriverAPI.h) emulates the camera at OpenNI2's driver interface.
#
# Driver repository: Debian's OpenNI2 2.2.0.33 reads only /etc/openni2/OpenNI.ini and has no
# OPENNI2_DRIVERS_PATH variable; it loads every lib*.so.0 in OpenNI2/Drivers next to the
# libOpenNI2.so.0 the process loaded (the path the loader used, symlinks not resolved). So the
# build makes a repository ${OPENNI2_REPO}:
#   libOpenNI2.so.0 -> the system's libOpenNI2.so.0 (symlink: the very same library)
#   OpenNI2/Drivers/libskinaid_oni_sim.so.0   (the emulated camera)
#   OpenNI2/Drivers/libOniFile.so.0 -> the system's OniFile driver (.oni playback)
# and test_openni2 carries ${OPENNI2_REPO} in its RUNPATH, so the loader picks that
# libOpenNI2.so.0 and OpenNI2 loads exactly these two drivers. The test checks it (library_path).
if(NOT SKINAID_WITH_OPENNI2)
  return()
endif()
find_package(Threads REQUIRED)
set(OPENNI2_REPO ${CMAKE_CURRENT_BINARY_DIR}/openni2_repo)
file(MAKE_DIRECTORY ${OPENNI2_REPO}/OpenNI2/Drivers)

add_library(skinaid_oni_sim_driver MODULE ${CMAKE_CURRENT_LIST_DIR}/sim_driver.cpp)
target_include_directories(skinaid_oni_sim_driver SYSTEM PRIVATE
  $<TARGET_PROPERTY:PkgConfig::SKINAID_OPENNI2,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(skinaid_oni_sim_driver PRIVATE Threads::Threads)
skinaid_warnings(skinaid_oni_sim_driver)
set_target_properties(skinaid_oni_sim_driver PROPERTIES
  PREFIX "lib" OUTPUT_NAME skinaid_oni_sim SUFFIX ".so.0"
  LIBRARY_OUTPUT_DIRECTORY ${OPENNI2_REPO}/OpenNI2/Drivers)

# The system's libOpenNI2.so.0 and its OniFile driver.
find_library(SKINAID_OPENNI2_SYSTEM_LIBRARY NAMES libOpenNI2.so.0 OpenNI2
             HINTS ${SKINAID_OPENNI2_LIBRARY_DIRS})
get_filename_component(_oni_lib_real ${SKINAID_OPENNI2_SYSTEM_LIBRARY} REALPATH)
get_filename_component(_oni_lib_dir ${SKINAID_OPENNI2_SYSTEM_LIBRARY} DIRECTORY)
file(CREATE_LINK ${_oni_lib_real} ${OPENNI2_REPO}/libOpenNI2.so.0 SYMBOLIC)
set(_onifile ${_oni_lib_dir}/OpenNI2/Drivers/libOniFile.so.0)
if(EXISTS ${_onifile})
  file(CREATE_LINK ${_onifile} ${OPENNI2_REPO}/OpenNI2/Drivers/libOniFile.so.0 SYMBOLIC)
  set(_have_onifile 1)
else()
  message(WARNING "OpenNI2's OniFile driver (${_onifile}) not found: .oni playback is not tested")
  set(_have_onifile 0)
endif()

skinaid_test(test_openni2 SOURCES ${CMAKE_CURRENT_LIST_DIR}/../test_openni2.cpp
  LIBS skinaid::hw PkgConfig::SKINAID_OPENNI2)
target_include_directories(test_openni2 PRIVATE ${CMAKE_CURRENT_LIST_DIR})
add_dependencies(test_openni2 skinaid_oni_sim_driver)
set_target_properties(test_openni2 PROPERTIES BUILD_RPATH ${OPENNI2_REPO})
target_compile_definitions(test_openni2 PRIVATE SKINAID_OPENNI2_REPO="${OPENNI2_REPO}"
                                                SKINAID_OPENNI2_HAVE_ONIFILE=${_have_onifile})

# OpenNI::initialize() failing: the same test binary started with LD_LIBRARY_PATH (searched
# before its RUNPATH) pointing at a repository whose OpenNI2/Drivers is empty.
set(OPENNI2_REPO_EMPTY ${CMAKE_CURRENT_BINARY_DIR}/openni2_repo_empty)
file(MAKE_DIRECTORY ${OPENNI2_REPO_EMPTY}/OpenNI2/Drivers)
file(CREATE_LINK ${_oni_lib_real} ${OPENNI2_REPO_EMPTY}/libOpenNI2.so.0 SYMBOLIC)
add_test(NAME hw_openni2_init_failure
         COMMAND test_openni2 --gtest_filter=OpenNI2Errors.InitialiseFailureGivesOpenNI2sError
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(hw_openni2_init_failure PROPERTIES
  TIMEOUT 60
  ENVIRONMENT "SKINAID_OPENNI2_EXPECT_INIT_FAILURE=1"
  ENVIRONMENT_MODIFICATION "LD_LIBRARY_PATH=path_list_prepend:${OPENNI2_REPO_EMPTY}")

# The CLI end to end (issue 6: `skinaid perceive --openni2 URI` runs the same pipeline as the
# simulated camera): openni2_sim_write_fridge renders the noise-free Kinect view of scenes/fridge
# (with the arm) into a frame file, and writes the Kinect model with OpenNI2's principal point
# (w/2, h/2); `skinaid perceive --camera kinect-static --camera-model THAT --no-noise` and
# `skinaid perceive --openni2 skinaid-sim://FILE` (the same frame through OpenNI2, 1 mm pixels,
# intrinsics from the field of view) must both succeed and agree on the points after the voxel
# grid and on the occupied voxels within 0.5 %; an unknown URI must exit 2 naming it.
add_executable(openni2_sim_write_fridge ${CMAKE_CURRENT_LIST_DIR}/write_fridge.cpp)
find_package(PCL 1.12 REQUIRED COMPONENTS common)  # self_filter.hpp holds PCL types
target_link_libraries(openni2_sim_write_fridge PRIVATE skinaid::sim ${PCL_LIBRARIES})
target_include_directories(openni2_sim_write_fridge PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_include_directories(openni2_sim_write_fridge SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(openni2_sim_write_fridge PRIVATE ${PCL_DEFINITIONS}
                           SKINAID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skinaid_warnings(openni2_sim_write_fridge)
if(SKINAID_BUILD_TOOLS)
  add_test(NAME hw_openni2_perceive_cli
           COMMAND sh -c [=[
set -u
d=$(mktemp -d /tmp/skinaid-openni2-XXXXXX)
fail=0
"$2" "$d/fridge.sim" "$d/kinect-openni2.yaml" || { echo "frame writer failed"; exit 1; }
"$1" perceive --camera kinect-static --camera-model "$d/kinect-openni2.yaml" --no-noise \
  --frames 1 --out "$d/sim" > "$d/sim.out" 2>&1 \
  || { cat "$d/sim.out"; echo "simulated perceive failed"; fail=1; }
LD_LIBRARY_PATH="$3${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  "$1" perceive --openni2 "skinaid-sim://$d/fridge.sim" --frames 1 --out "$d/oni" > "$d/oni.out" 2>&1 \
  || { echo "openni2 perceive failed"; fail=1; }
cat "$d/sim.out" "$d/oni.out"
grep -q "1 frame(s) from openni2, 640x480" "$d/oni.out" || { echo "no openni2 frame"; fail=1; }
for f in cloud.pcd map.bt depth.png map_slice.png; do
  [ -s "$d/oni/$f" ] || { echo "missing $f"; fail=1; }
done
agree() {  # name, simulated, through OpenNI2: within 0.5 %
  echo "$1: simulated ${2:-?}, through OpenNI2 ${3:-?}"
  if [ -n "$2" ] && [ -n "$3" ] && [ "$2" -gt 0 ]; then
    diff=$(( $2 > $3 ? $2 - $3 : $3 - $2 ))
    [ $(( 1000 * diff )) -le $(( 5 * $2 )) ] || { echo "$1 differ by more than 0.5 %"; fail=1; }
  else
    fail=1
  fi
}
agree "occupied voxels" "$(sed -n 's/.*: \([0-9]*\) occupied.*/\1/p' "$d/sim.out")" \
  "$(sed -n 's/.*: \([0-9]*\) occupied.*/\1/p' "$d/oni.out")"
agree "points after the voxel grid" "$(sed -n 's/.*; \([0-9]*\) points after.*/\1/p' "$d/sim.out")" \
  "$(sed -n 's/.*; \([0-9]*\) points after.*/\1/p' "$d/oni.out")"
LD_LIBRARY_PATH="$3" "$1" perceive --openni2 bogus://cam --out "$d/bad" > "$d/bad.out" 2>&1
rc=$?
cat "$d/bad.out"
[ "$rc" -eq 2 ] || { echo "unknown URI: exit code $rc (expected 2)"; fail=1; }
grep -q "unknown OpenNI2 device URI 'bogus://cam'" "$d/bad.out" || { echo "URI not named"; fail=1; }
rm -rf "$d"
exit $fail
]=] sh $<TARGET_FILE:skinaid> $<TARGET_FILE:openni2_sim_write_fridge> ${OPENNI2_REPO})
  set_tests_properties(hw_openni2_perceive_cli PROPERTIES TIMEOUT 120 LABELS cli)
endif()
