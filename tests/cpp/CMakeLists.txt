# C++ unit tests (Boost.Test from the cmeel-boost wheel), run by ctest.
find_package(Boost REQUIRED COMPONENTS unit_test_framework)

set(GAITOPT_TEST_ROBOT "${PROJECT_SOURCE_DIR}/robots/humanoid23/humanoid23.urdf")
set(GAITOPT_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

function(gaitopt_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gaitopt::hzd Boost::unit_test_framework gaitopt_warnings)
  target_compile_definitions(${name} PRIVATE
    BOOST_TEST_DYN_LINK
    GAITOPT_TEST_ROBOT="${GAITOPT_TEST_ROBOT}"
    GAITOPT_TEST_DATA="${GAITOPT_TEST_DATA}")
  set_target_properties(${name} PROPERTIES
    BUILD_RPATH "${GAITOPT_CMEEL_PREFIX}/lib;${GAITOPT_CASADI_DIR};$<TARGET_FILE_DIR:gaitopt::hzd>")
  # The launcher puts the shared libraries of the *running* environment's pin and casadi
  # wheels on the library path: a pip build in an isolated environment leaves RPATHs to
  # a folder that no longer exists.
  set_target_properties(${name} PROPERTIES TEST_LAUNCHER
    "${CMAKE_CURRENT_SOURCE_DIR}/run_with_wheel_libs.sh")
  add_test(NAME ${name} COMMAND ${name})
  # The Python of the build (the venv's interpreter, also for pip's isolated builds): a
  # `python3` on PATH may be another one (e.g. a pyenv shim running ctest).
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "GAITOPT_PYTHON=${Python_EXECUTABLE}")
endfunction()

gaitopt_add_test(test_robot_model)
gaitopt_add_test(test_symbolic)
gaitopt_add_test(test_bezier)
gaitopt_add_test(test_mirror)
gaitopt_add_test(test_impact)
gaitopt_add_test(test_constraints)
gaitopt_add_test(test_stall_guard)
gaitopt_add_test(test_split_derivatives)
gaitopt_add_test(test_variant)
gaitopt_add_test(test_options)
