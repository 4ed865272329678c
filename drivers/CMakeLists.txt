# drivers: Linux implementations of hal (SocketCAN, DroneCAN codec).
omav_glob_library(omav_drivers ${CMAKE_CURRENT_SOURCE_DIR} DEPS omav_hal Threads::Threads)
