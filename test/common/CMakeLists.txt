# Helpers shared by several test folders.
add_library(tandem_test_allocation_probe OBJECT allocation_probe.cpp)
target_include_directories(tandem_test_allocation_probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tandem_test_allocation_probe PRIVATE tandem::warnings)
