# YARP's protocol, spoken natively (YARP is not packaged in Debian). A top-level module that
# depends on nothing of panoview (its clients use POSIX sockets): robot/ uses it as it would
# an external library, and other tools can take it.
add_library(panoview_yarp STATIC src/protocol.cpp src/client.cpp)
add_library(panoview::yarp ALIAS panoview_yarp)
target_include_directories(panoview_yarp PUBLIC include)
target_link_libraries(panoview_yarp PRIVATE Threads::Threads)
