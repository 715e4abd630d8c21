"""quadtether: a Gymnasium-style environment over the quadtether C core (libquadtether).

    env = quadtether.Env(config="config.yaml", scenario="delivery", overrides={"model.m_p": 0.8})
    obs, info = env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(action)

The observation is the config's controller.nn.inputs normalised with its offsets and scales,
the action the raw network outputs y for controller.nn.outputs: a policy trained here flies
unchanged as controller.type nn. See README "Python and training".
"""

from .env import ConfigError, Env, RULES, default_config
from .vec import VecEnv
from .expert import expert_rollouts

__all__ = ["Env", "VecEnv", "ConfigError", "RULES", "default_config", "expert_rollouts"]
__version__ = "0.1.0"
