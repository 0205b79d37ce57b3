# Injected into each interface package by scripts/setup.sh (-DCMAKE_PROJECT_INCLUDE).
#
# The ROS 2 wheels were built under /opt/python/cp3XX-cp3XX/, and the CMake targets
# their message packages export (std_msgs, geometry_msgs, action_msgs, ...) still name
# Python's and numpy's include directories there.  Those folders do not exist here,
# and CMake refuses to generate a build that uses such a target.  The generators find
# this machine's Python and numpy headers for themselves, so once the package's own
# CMakeLists has run, the stale entries are dropped from every imported target.

function(midca_drop_wheel_includes)
  get_property(targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      list(FILTER dirs EXCLUDE REGEX "^/opt/python/")
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${dirs}")
    endif()
  endforeach()
endfunction()

cmake_language(DEFER CALL midca_drop_wheel_includes)
