# One interface target carries the warning and sanitizer flags, so no global flags leak into
# third-party code and every Tandem target opts in by linking tandem::warnings.
add_library(tandem_warnings INTERFACE)
add_library(tandem::warnings ALIAS tandem_warnings)
target_compile_options(tandem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor)
if(TANDEM_WARNINGS_AS_ERRORS)
  target_compile_options(tandem_warnings INTERFACE -Werror)
endif()
if(TANDEM_SANITIZE)
  target_compile_options(tandem_warnings INTERFACE -fsanitize=address,undefined
                                                   -fno-omit-frame-pointer)
  target_link_options(tandem_warnings INTERFACE -fsanitize=address,undefined)
endif()
