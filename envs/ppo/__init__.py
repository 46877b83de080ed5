"""A PPO baseline through brax (issue 19 item 4): the Nao's Sprint objective behind brax's
environment interface (``envs.ppo.env``) and brax's PPO trained and evaluated on it
(``envs.ppo.train``); the CLI is ``scripts/ppo.py``, the setup docs/studies.md's "PPO
baseline"."""
