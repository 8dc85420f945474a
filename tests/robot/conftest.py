"""Fixtures for the robot-model tests: the spec and each engine, loaded once."""

from __future__ import annotations

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for `engines`

import engines

from gaitopt.robot import load_robot


@pytest.fixture(scope="package")
def spec():
    return load_robot()


@pytest.fixture(scope="package")
def pin_engine(spec):
    pytest.importorskip("pinocchio")
    return engines.PinEngine(spec)


@pytest.fixture(scope="package")
def mj_engine(spec):
    pytest.importorskip("mujoco")
    return engines.MjEngine(spec)


@pytest.fixture(scope="package")
def pb_engine(spec):
    pytest.importorskip("pybullet")
    eng = engines.PbEngine(spec)
    yield eng
    eng.close()
