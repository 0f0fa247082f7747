add_library(tandem_dynamics
  src/model.cpp
  src/read_file.cpp
  src/urdf.cpp
  src/workspace.cpp
  src/kinematics.cpp
  src/rnea.cpp
  src/aba.cpp
  src/collision.cpp
  src/rnea_derivatives.cpp
  src/aba_derivatives.cpp
  src/hybrid_split.cpp
  src/hybrid_dynamics.cpp
  src/hybrid_dynamics_derivatives.cpp
  src/energy.cpp)
add_library(tandem::dynamics ALIAS tandem_dynamics)
target_include_directories(tandem_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_dynamics
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model ${console_bridge_LIBRARIES} tandem::warnings)
