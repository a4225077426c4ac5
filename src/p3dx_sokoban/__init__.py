"""p3dx_sokoban: the ROS side (robot link, simulator, control module)."""
# The generated messages (p3dx_sokoban.msg) live in the catkin devel/install space, this
# source in src/. Whichever copy of the package is imported first, make the other part of it:
# catkin's relay for 'pelea' puts src/ first on sys.path, which would hide p3dx_sokoban.msg.
from pkgutil import extend_path

__path__ = extend_path(__path__, __name__)
