"""p3dx_sokoban: the ROS side (robot link, simulator, control module)."""
