"""Package discovery: graspal (its ``graspal/app/conf`` links to the top-level ``conf/``)."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["graspal", "graspal.*"]))
