"""The pybullet backend: a simulated uBot-6-like robot (DESIGN §6). Its modules import pybullet, but for config."""
