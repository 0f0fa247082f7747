# Side-by-side benchmark against Pinocchio's C++ library, taken from the `pin` wheel (PyPI),
# which ships headers and shared libraries under site-packages/cmeel.prefix. Included by
# bench/CMakeLists.txt when TANDEM_BENCH_PINOCCHIO is ON: the one translation unit takes minutes
# and gigabytes to compile.
#
#   TANDEM_PYTHON            Python that has `pin` installed (the test set-up's .venv)
#   TANDEM_PINOCCHIO_PREFIX  prefix with include/pinocchio and lib/libpinocchio_*.so (default,
#                            when empty: <purelib of TANDEM_PYTHON>/cmeel.prefix)
#
# Eigen and urdf_model headers come from the system (the wheel ships neither); Boost and
# tinyxml2 come from the wheel. The wheel's libraries are built for baseline x86-64 with
# 16-byte Eigen alignment: never add -march=native to this target (the URDF loader then
# crashes freeing the model), and keep the EIGEN_* definitions below.
set(TANDEM_PINOCCHIO_PREFIX "" CACHE PATH
    "Prefix with include/pinocchio and lib/libpinocchio_*.so (empty: TANDEM_PYTHON's cmeel.prefix)")

set(_pin_prefix "${TANDEM_PINOCCHIO_PREFIX}")
if(NOT _pin_prefix)
  if(NOT TANDEM_PYTHON)
    message(FATAL_ERROR "TANDEM_BENCH_PINOCCHIO: set TANDEM_PYTHON (a Python with `pin`) or TANDEM_PINOCCHIO_PREFIX")
  endif()
  execute_process(
    COMMAND "${TANDEM_PYTHON}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
    OUTPUT_VARIABLE _purelib OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "TANDEM_BENCH_PINOCCHIO: running ${TANDEM_PYTHON} failed: ${_err}")
  endif()
  set(_pin_prefix "${_purelib}/cmeel.prefix")
endif()

set(_pin_libs pinocchio_default pinocchio_parsers tinyxml2)
foreach(_f include/pinocchio/config.hpp include/pinocchio/parsers/urdf.hpp include/tinyxml2.h)
  if(NOT EXISTS "${_pin_prefix}/${_f}")
    message(FATAL_ERROR "TANDEM_BENCH_PINOCCHIO: ${_pin_prefix}/${_f} not found; install `pin` "
                        "into TANDEM_PYTHON (pip install pin) or set TANDEM_PINOCCHIO_PREFIX")
  endif()
endforeach()
set(_pin_lib_files)
foreach(_l ${_pin_libs})
  if(NOT EXISTS "${_pin_prefix}/lib/lib${_l}.so")
    message(FATAL_ERROR "TANDEM_BENCH_PINOCCHIO: ${_pin_prefix}/lib/lib${_l}.so not found")
  endif()
  list(APPEND _pin_lib_files "${_pin_prefix}/lib/lib${_l}.so")
endforeach()
file(STRINGS "${_pin_prefix}/include/pinocchio/config.hpp" _pin_version_line
     REGEX "define PINOCCHIO_VERSION \"")
string(REGEX REPLACE ".*\"(.*)\".*" "\\1" _pin_version "${_pin_version_line}")
message(STATUS "bench_pinocchio: Pinocchio ${_pin_version} from ${_pin_prefix}")
if(CMAKE_CXX_FLAGS MATCHES "march=native" OR CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE} MATCHES "march=native")
  message(WARNING "bench_pinocchio: -march=native in CMAKE_CXX_FLAGS breaks the ABI with the wheel's libraries")
endif()

find_path(TANDEM_URDF_MODEL_INCLUDE_DIR urdf_model/model.h PATHS /usr/include REQUIRED
          DOC "System urdf_model headers (liburdfdom-headers-dev)")

add_executable(bench_pinocchio bench_pinocchio.cpp)
target_include_directories(bench_pinocchio SYSTEM PRIVATE "${_pin_prefix}/include")
target_link_libraries(bench_pinocchio PRIVATE ${_pin_lib_files} Eigen3::Eigen benchmark::benchmark)
if(TARGET tandem::warnings)
  target_link_libraries(bench_pinocchio PRIVATE tandem::warnings)
endif()
target_compile_definitions(bench_pinocchio PRIVATE
  TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  # ABI with the wheel (built for baseline x86-64).
  EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1
  # What the wheel's pinocchioTargets.cmake gives consumers of pinocchio_default/_parsers.
  BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
  BOOST_FUSION_INVOKE_MAX_ARITY=12 PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION PINOCCHIO_WITH_URDFDOM)
set_target_properties(bench_pinocchio PROPERTIES BUILD_RPATH "${_pin_prefix}/lib"
                                                 INSTALL_RPATH "${_pin_prefix}/lib")
