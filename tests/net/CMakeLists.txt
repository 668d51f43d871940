# Tests of the net module (issue 9), one fragment per part.
include(${CMAKE_CURRENT_LIST_DIR}/net.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/validity.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/security.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/depth.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/safety.cmake)
