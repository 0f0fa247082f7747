# Messages from the network, safely: checked decoding of the generated LCM types (field lists
# walked before lcm-gen's decoder runs), checked encoding, and subscriptions that deliver only
# decoded messages or the reason one was rejected; fields quoted for statuses; signed goals
# (HMAC-SHA-256, OpenSSL).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(tandem_messaging src/checked.cpp src/quote.cpp src/auth.cpp)
add_library(tandem::messaging ALIAS tandem_messaging)
target_include_directories(tandem_messaging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_messaging PUBLIC tandem::lcmtypes PRIVATE OpenSSL::Crypto
                                                                      tandem::warnings)
