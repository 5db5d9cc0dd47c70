# YARP's protocol, spoken natively (YARP is not packaged in Debian). Stand-alone: no
# dependency on the rest of panoview (its clients use POSIX sockets), so other tools can use it.
add_library(panoview_yarp STATIC src/protocol.cpp src/client.cpp)
add_library(panoview::yarp ALIAS panoview_yarp)
target_include_directories(panoview_yarp PUBLIC include)
target_link_libraries(panoview_yarp PRIVATE Threads::Threads)
