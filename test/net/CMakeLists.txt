# Tests over real UDP multicast. Each runs inside a private network namespace through
# tools/netns-run; gtest_discover_tests is not used, since discovery would run outside it.
set(_netns_run ${PROJECT_SOURCE_DIR}/tools/netns-run)

add_executable(tandem_net_udpm_test lcm_udpm_test.cpp)
# Field-by-field comparison of messages, shared with test/messaging.
target_include_directories(tandem_net_udpm_test PRIVATE ${PROJECT_SOURCE_DIR}/test/messaging)
target_link_libraries(tandem_net_udpm_test PRIVATE GTest::gtest_main tandem::messaging
                                                   tandem::warnings)
add_test(NAME net.lcm_udpm_in_private_namespace
         COMMAND ${_netns_run} $<TARGET_FILE:tandem_net_udpm_test>)

# The helper itself: lo is the only interface inside, and CMD's exit code comes back out.
add_test(NAME net.netns_run_has_only_loopback COMMAND ${_netns_run} -- ${_netns_run} --check)
add_test(NAME net.netns_run_keeps_exit_code
         COMMAND bash -c "\"$0\" sh -c 'exit 7'; test $? -eq 7" ${_netns_run})

set_tests_properties(net.lcm_udpm_in_private_namespace net.netns_run_has_only_loopback
                     net.netns_run_keeps_exit_code PROPERTIES TIMEOUT 60)

# --two-hosts: host 2 is another namespace, reached over the veth pair only, with the one-hop
# URL; neither sees an interface of the host.
add_test(NAME net.netns_run_two_hosts
  COMMAND ${_netns_run} --two-hosts bash -c [=[
    set -e
    [[ $TANDEM_LCM_URL == *ttl=1 ]]
    [[ "$(ls /sys/class/net | sort | xargs)" == "lo tandem0" ]]
    $TANDEM_PEER_EXEC cat /proc/self/net/dev | grep -q tandem1
    ! $TANDEM_PEER_EXEC cat /proc/self/net/dev | grep -q tandem0
    echo two hosts ok]=])
set_tests_properties(net.netns_run_two_hosts PROPERTIES PASS_REGULAR_EXPRESSION "two hosts ok"
                     TIMEOUT 60)
