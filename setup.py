"""Package discovery: graspal (its ``graspal/conf`` links to the top-level ``conf/``)."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["graspal", "graspal.*"]))
