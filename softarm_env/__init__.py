"""softarm-env: MuJoCo/Gymnasium soft robot arms made of elastic rods, and their analytical elastica.

Importing the package is cheap: it chooses the headless OpenGL backend (before mujoco is imported)
and registers the environment ids (entry-point strings) as soon as Gymnasium's registry is loaded;
it imports neither mujoco, nor Gymnasium, nor the environment modules itself.
"""

from softarm_env.rendering import configure_gl_backend

configure_gl_backend()

from softarm_env._lazy_registration import register_when_gymnasium_loads  # noqa: E402
from softarm_env.envs import register_envs  # noqa: E402

register_when_gymnasium_loads(register_envs)

__version__ = "0.1.0"
