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
  gait.cpp)
target_link_libraries(_core PRIVATE gaitopt::hzd pybind11::headers gaitopt_warnings)
target_compile_definitions(_core PRIVATE GAITOPT_VERSION="${PROJECT_VERSION}")
set_target_properties(_core PROPERTIES
  BUILD_RPATH "$<TARGET_FILE_DIR:gaitopt::hzd>;${GAITOPT_CMEEL_PREFIX}/lib;${GAITOPT_CASADI_DIR}"
  INSTALL_RPATH "$ORIGIN;$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../casadi")

# Installed inside the gaitopt package: site-packages/gaitopt/{_core*.so, libhzd.so}.
install(TARGETS _core hzd LIBRARY DESTINATION gaitopt RUNTIME DESTINATION gaitopt)
