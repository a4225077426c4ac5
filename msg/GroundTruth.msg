# The simulator's true world, for tests and rviz (frame: map; cell 1,1 at the origin).
Header header
SimObject[] robots
SimObject[] boxes
