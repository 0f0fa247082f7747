# One interface target carries the warning and sanitizer flags, so no global flags leak into
# third-party code and every Tandem target opts in by linking tandem::warnings.
add_library(tandem_warnings INTERFACE)
add_library(tandem::warnings ALIAS tandem_warnings)
target_compile_options(tandem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor)
if(TANDEM_WARNINGS_AS_ERRORS)
  target_compile_options(tandem_warnings INTERFACE -Werror)
endif()
if((TANDEM_SANITIZE OR TANDEM_FUZZ) AND TANDEM_TSAN)
  message(FATAL_ERROR "TANDEM_TSAN cannot be combined with TANDEM_SANITIZE or TANDEM_FUZZ")
endif()
# Every finding ends the process: ASan stops at its first report, and UBSan is made to as well
# (its default is to print and go on).
if(TANDEM_SANITIZE OR TANDEM_FUZZ)
  target_compile_options(tandem_warnings INTERFACE -fsanitize=address,undefined
                                                   -fno-sanitize-recover=undefined
                                                   -fno-omit-frame-pointer)
  target_link_options(tandem_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(TANDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TANDEM_FUZZ needs clang (libFuzzer): CMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every Tandem target; the harnesses link libFuzzer itself.
  target_compile_options(tandem_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(TANDEM_TSAN)
  target_compile_options(tandem_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(tandem_warnings INTERFACE -fsanitize=thread)
endif()
