"""rl: batched MuJoCo humanoid-walking environment, paper rewards, PPO training (rsl-rl-lib) and policy export.

See docs/rl.md.
"""
