# gaitopt._core: the pybind11 module over the hzd library, one binding file per concept.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
find_package(pybind11 CONFIG REQUIRED)

python_add_library(_core MODULE WITH_SOABI
  module.cpp
  robot_model.cpp
  dynamics.cpp
  mirror.cpp
  options.cpp
  variant.cpp
  gait.cpp
  kernels.cpp)
target_link_libraries(_core PRIVATE gaitopt::hzd pybind11::headers gaitopt_warnings)
target_compile_definitions(_core PRIVATE GAITOPT_VERSION="${PROJECT_VERSION}")
set_target_properties(_core PROPERTIES
  BUILD_RPATH "$<TARGET_FILE_DIR:gaitopt::hzd>;${GAITOPT_CMEEL_PREFIX}/lib;${GAITOPT_CASADI_DIR}"
  INSTALL_RPATH "$ORIGIN;$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../casadi")

# Installed inside the gaitopt package: site-packages/gaitopt/{_core*.so, libhzd.so}.
install(TARGETS _core hzd LIBRARY DESTINATION gaitopt RUNTIME DESTINATION gaitopt)

# The bundled robot's derivative kernels, compiled once per build of the core with its
# default options and shipped as site-packages/gaitopt/kernels (on the kernel search path,
# python/gaitopt/kernels.py): `derivatives auto` finds them on a fresh install. Reruns when
# the core or the robot changes; kernels whose key did not change are kept.
option(GAITOPT_PRECOMPILE_KERNELS "Compile the bundled robot's derivative kernels at build time" ON)
if(GAITOPT_PRECOMPILE_KERNELS)
  set(GAITOPT_KERNEL_OUT "${PROJECT_BINARY_DIR}/kernels")
  file(GLOB GAITOPT_ROBOT_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/robots/humanoid23/*.yaml"
       "${PROJECT_SOURCE_DIR}/robots/humanoid23/*.urdf")
  file(GLOB GAITOPT_ROBOT_PY CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/gaitopt/robot/*.py")
  add_custom_command(
    OUTPUT "${GAITOPT_KERNEL_OUT}/stamp"
    COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/cmake/compile_kernels.py" "$<TARGET_FILE:_core>"
            "${PROJECT_SOURCE_DIR}/python" "${GAITOPT_KERNEL_OUT}" "${PROJECT_SOURCE_DIR}/robots/humanoid23"
    COMMAND "${CMAKE_COMMAND}" -E touch "${GAITOPT_KERNEL_OUT}/stamp"
    DEPENDS _core "${PROJECT_SOURCE_DIR}/cmake/compile_kernels.py"
            "${PROJECT_SOURCE_DIR}/python/gaitopt/kernels.py" "${PROJECT_SOURCE_DIR}/python/gaitopt/problem.py"
            ${GAITOPT_ROBOT_FILES} ${GAITOPT_ROBOT_PY}
    COMMENT "Compiling the derivative kernels of robots/humanoid23 (minutes on a first build)"
    USES_TERMINAL VERBATIM)
  add_custom_target(gaitopt_kernels ALL DEPENDS "${GAITOPT_KERNEL_OUT}/stamp")
  install(DIRECTORY "${GAITOPT_KERNEL_OUT}/" DESTINATION gaitopt/kernels
          FILES_MATCHING PATTERN "node_*.so")
endif()
