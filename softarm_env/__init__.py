"""softarm-env: MuJoCo/Gymnasium soft robot arms made of elastic rods, and their analytical elastica.

Importing the package is cheap: it chooses the headless OpenGL backend (before mujoco is imported)
and registers the environment ids; it imports neither mujoco nor gymnasium's MuJoCo modules.
"""

from softarm_env.rendering import configure_gl_backend

configure_gl_backend()

__version__ = "0.1.0"
