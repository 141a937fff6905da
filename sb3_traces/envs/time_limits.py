"""The time limit (gymnasium's ``max_episode_steps``) of each registered env, in a module that
imports nothing, so that registering the envs loads none of their compiled dynamics."""

#: the pole-and-cart: a trial ends at failure or at the paper's criterion of 10,000 steps balanced
CARTPOLE = 10_000
#: the hexapod, for reporting: 10 of the paper's 100-step performance windows (about 6 minutes of
#: robot time); the task itself is continuing
HEXAPOD = 1000
#: puddle-world: RLPy's episode cap
PUDDLE_WORLD = 1000
#: mountain-car on a grid: 5 x gymnasium's 200 (see ``sb3_traces.envs.study``)
MOUNTAIN_CAR = 1000
#: the 21-state random walk: P(an episode lasts this long) < 1e-40, so it never binds
RANDOM_WALK = 10_000
