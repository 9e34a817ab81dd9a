"""ROS 2 interop: message types, recording runs as bags, a live Foxglove server, replaying bags."""
