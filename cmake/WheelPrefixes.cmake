# Locate the CMake packages shipped inside PyPI wheels of the Python that runs the build:
#   pin      -> <site-packages>/cmeel.prefix  (Pinocchio, Boost, Eigen, urdfdom, coal)
#   casadi   -> <site-packages>/casadi        (libcasadi, Ipopt plugin, casadi/cmake)
# The prefixes are appended to CMAKE_PREFIX_PATH and remembered for RPATHs so that the
# built module finds the same shared libraries at run time, relative to itself.
function(gaitopt_find_wheel_prefixes)
  if(NOT Python_EXECUTABLE)
    find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
  endif()
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import importlib.util as u, os, sys\nfor m in ('cmeel', 'casadi'):\n    s = u.find_spec(m)\n    print(os.path.dirname(os.path.dirname(s.origin)) if s and s.origin else '')"
    OUTPUT_VARIABLE _out OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
  string(REPLACE "\n" ";" _dirs "${_out}")
  list(GET _dirs 0 _cmeel_site)
  list(GET _dirs 1 _casadi_site)
  if(NOT _cmeel_site OR NOT EXISTS "${_cmeel_site}/cmeel.prefix")
    message(FATAL_ERROR "gaitopt: the 'pin' wheel (cmeel.prefix) was not found for ${Python_EXECUTABLE}; pip install pin cmeel-eigen cmeel-urdfdom-headers")
  endif()
  if(NOT _casadi_site OR NOT EXISTS "${_casadi_site}/casadi/cmake")
    message(FATAL_ERROR "gaitopt: the 'casadi' wheel was not found for ${Python_EXECUTABLE}; pip install casadi")
  endif()
  # pip's isolated builds use a new temporary environment each time: forget package
  # locations cached from an earlier environment so find_package searches again.
  if(DEFINED CACHE{GAITOPT_CMEEL_PREFIX} AND NOT GAITOPT_CMEEL_PREFIX STREQUAL "${_cmeel_site}/cmeel.prefix")
    get_cmake_property(_cached CACHE_VARIABLES)
    foreach(_v IN LISTS _cached)
      if(_v MATCHES "_DIR$")
        unset(${_v} CACHE)
      endif()
    endforeach()
  endif()
  set(GAITOPT_CMEEL_PREFIX "${_cmeel_site}/cmeel.prefix" CACHE PATH "cmeel prefix (pin wheel)" FORCE)
  set(GAITOPT_CASADI_DIR "${_casadi_site}/casadi" CACHE PATH "casadi wheel dir" FORCE)
  list(APPEND CMAKE_PREFIX_PATH "${GAITOPT_CMEEL_PREFIX}" "${GAITOPT_CASADI_DIR}/cmake")
  set(CMAKE_PREFIX_PATH "${CMAKE_PREFIX_PATH}" PARENT_SCOPE)
  set(casadi_DIR "${GAITOPT_CASADI_DIR}/cmake" PARENT_SCOPE)
  message(STATUS "gaitopt: Pinocchio from ${GAITOPT_CMEEL_PREFIX}, CasADi from ${GAITOPT_CASADI_DIR}")
endfunction()
