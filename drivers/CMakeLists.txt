# drivers: Linux implementations of hal (SocketCAN, DroneCAN codec, UDP state, operator socket).
omav_glob_library(omav_drivers ${CMAKE_CURRENT_SOURCE_DIR} DEPS omav_hal Threads::Threads
                  EXCLUDE dds)
# drivers/dds: ROS 2 on the wire through Eclipse Cyclone DDS (its own library, omav_dds, so
# only what speaks DDS links libddsc; docs/ros2-wire.md).
if(OMAV_DDS)
  add_subdirectory(dds)
endif()
