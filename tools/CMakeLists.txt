# The obstacle room of the shipped scenarios (config/maps/room.bt): make_room_map OUT.bt.
find_package(octomap REQUIRED)
add_executable(make_room_map make_room_map.cpp)
target_link_libraries(make_room_map PRIVATE octomap tandem::warnings)
