# Sparse LDL^T for Ipopt's KKT systems. A shared library named as Pardiso is, which Ipopt 3.11
# loads by that name for linear_solver pardiso (src/pardiso_api.cpp says how).
add_library(tandem_kkt SHARED src/ldlt.cpp src/pardiso_api.cpp)
add_library(tandem::kkt ALIAS tandem_kkt)
set_target_properties(tandem_kkt PROPERTIES OUTPUT_NAME pardiso)
target_include_directories(tandem_kkt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# METIS (libmetis-dev) for the nested-dissection ordering of the larger KKT matrices.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
target_include_directories(tandem_kkt SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
# BLAS (libopenblas-dev) for the large fronts' products.
find_package(BLAS REQUIRED)
target_link_libraries(tandem_kkt PUBLIC Eigen3::Eigen PRIVATE ${METIS_LIBRARY} BLAS::BLAS
                                                               tandem::warnings)
