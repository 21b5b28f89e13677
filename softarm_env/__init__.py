"""softarm-env: MuJoCo/Gymnasium soft robot arms made of elastic rods, and their analytical elastica.

Importing the package is cheap: it chooses the headless OpenGL backend (before mujoco is imported)
and registers the environment ids through entry-point strings; it imports neither mujoco nor the
environment modules.
"""

from softarm_env.rendering import configure_gl_backend

configure_gl_backend()

from softarm_env.envs import register_envs  # noqa: E402  (after the GL choice, by design)

register_envs()

__version__ = "0.1.0"
