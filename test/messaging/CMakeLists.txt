# Checked encode/decode for every message type, memq:// round trip, and the Python types reading
# the C++ types' bytes.
tandem_add_gtest(tandem_messaging_test checked_decode_test.cpp memq_test.cpp received_test.cpp)
target_link_libraries(tandem_messaging_test PRIVATE tandem::messaging tandem_test_allocation_probe)

add_executable(tandem_messaging_write_wire_fixtures write_wire_fixtures.cpp)
target_link_libraries(tandem_messaging_write_wire_fixtures PRIVATE tandem::messaging
                                                                  tandem::warnings)
add_test(NAME messaging.python_wire_compatibility
         COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python_wire_test.py
                 $<TARGET_FILE:tandem_messaging_write_wire_fixtures>
                 ${CMAKE_CURRENT_BINARY_DIR}/wire_fixtures)
set_tests_properties(messaging.python_wire_compatibility
                     PROPERTIES ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" TIMEOUT 60)
