# hzd: the C++ core library. The gait problem is split by job: options, variant, and
# src/gait/ (context, domain functions, transcription, derivative plan, Ipopt instances,
# initial point, trajectories, lift), with the solve orchestration in gait_problem.cpp.
add_library(hzd SHARED
  src/robot_model.cpp
  src/dynamics.cpp
  src/symbolic.cpp
  src/bezier.cpp
  src/mirror.cpp
  src/impact.cpp
  src/nlp_builder.cpp
  src/node_kernels.cpp
  src/split_derivatives.cpp
  src/gait_options.cpp
  src/variant.cpp
  src/gait/context.cpp
  src/gait/domain_functions.cpp
  src/gait/transcription.cpp
  src/gait/derivative_plan.cpp
  src/gait/ipopt_instances.cpp
  src/gait/initial_point.cpp
  src/gait/trajectory.cpp
  src/gait/lift.cpp
  src/gait_problem.cpp)
add_library(gaitopt::hzd ALIAS hzd)
target_include_directories(hzd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hzd
  PUBLIC pinocchio::pinocchio_default pinocchio::pinocchio_parsers casadi::casadi
  PRIVATE gaitopt_warnings ${CMAKE_DL_LIBS})
# The SX unit is the slow one (Pinocchio's templates on casadi::SX): -O1 keeps it to
# about a minute, and generated code, not this unit, is what runs in the solver loop.
set_source_files_properties(src/symbolic.cpp PROPERTIES COMPILE_OPTIONS "-O1")
# Find libpinocchio* and libcasadi next to the installed module (site-packages layout).
set_target_properties(hzd PROPERTIES
  BUILD_RPATH "${GAITOPT_CMEEL_PREFIX}/lib;${GAITOPT_CASADI_DIR}"
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../casadi")
