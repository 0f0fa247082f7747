tandem_add_gtest(test_kkt test_ldlt.cpp)
target_link_libraries(test_kkt PRIVATE tandem::kkt tandem_test_allocation_probe)
