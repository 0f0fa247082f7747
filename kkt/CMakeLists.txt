# Sparse LDL^T for Ipopt's KKT systems. A shared library named as Pardiso is, which Ipopt 3.11
# loads by that name for linear_solver pardiso (src/pardiso_api.cpp says how).
add_library(tandem_kkt SHARED src/ldlt.cpp src/pardiso_api.cpp)
add_library(tandem::kkt ALIAS tandem_kkt)
set_target_properties(tandem_kkt PROPERTIES OUTPUT_NAME pardiso)
target_include_directories(tandem_kkt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# BLAS (libopenblas-dev) for the large fronts' products.
find_package(BLAS REQUIRED)
target_link_libraries(tandem_kkt PUBLIC Eigen3::Eigen PRIVATE BLAS::BLAS tandem::warnings)
