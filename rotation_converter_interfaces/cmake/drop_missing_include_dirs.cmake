# Workaround for the ROS 2 wheels from PyPI (a no-op on a normal ROS install):
# some imported targets of the wheels (e.g. <pkg>__rosidl_generator_py) list
# include folders of the machine the wheels were built on
# (/opt/python/cp311-cp311/include/python3.11), and CMake's generate step then
# stops with "Imported target ... includes non-existent path".  Drop only the
# folders that do not exist from the imported targets known here.
if(NOT CMAKE_VERSION VERSION_LESS 3.21)
  get_directory_property(_rc_imported_targets IMPORTED_TARGETS)
  foreach(_rc_target IN LISTS _rc_imported_targets)
    get_target_property(_rc_dirs ${_rc_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _rc_dirs)
      continue()
    endif()
    set(_rc_kept "")
    set(_rc_changed FALSE)
    foreach(_rc_dir IN LISTS _rc_dirs)
      if(_rc_dir MATCHES "^\\$<" OR EXISTS "${_rc_dir}")
        list(APPEND _rc_kept "${_rc_dir}")
      else()
        set(_rc_changed TRUE)
      endif()
    endforeach()
    if(_rc_changed)
      message(STATUS "${PROJECT_NAME}: dropping non-existent include folders of ${_rc_target}")
      set_target_properties(${_rc_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_rc_kept}")
    endif()
  endforeach()
endif()

