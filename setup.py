"""ament_python package definition for vehicle_sim (works with colcon and with pip)."""

import xml.etree.ElementTree as ET
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = 'vehicle_sim'
# The version is package.xml's (the one place it is written), as ament_python packages do.
VERSION = ET.parse(Path(__file__).resolve().parent / 'package.xml').findtext('version')

setup(
    name=PACKAGE,
    version=VERSION,
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={
        'vehicle_sim': ['presets/*.yaml', 'data/*.csv', 'data/sweeps/*.yaml', 'graph/fastdds.xml'],
        'scenario_player': ['scenarios/*.yaml'],
    },
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
        (
            f'share/{PACKAGE}/config',
            [*glob('vehicle_sim/presets/*.yaml'), 'vehicle_sim/graph/fastdds.xml'],
        ),
        (f'share/{PACKAGE}/scenarios', glob('scenario_player/scenarios/*.yaml')),
        (f'share/{PACKAGE}/foxglove', glob('foxglove/*.json')),
    ],
    install_requires=[
        'numpy>=1.26,<3',
        'numba>=0.68,<0.69',
        'mcap>=1.2,<2',
        'PyYAML>=6,<7',
        'scipy>=1.11,<2',
        'matplotlib>=3.8,<4',
        'foxglove-sdk>=0.30,<0.31',
        'threadpoolctl>=3.5,<4',
    ],
    zip_safe=True,
    maintainer='vehicle_sim maintainers',
    maintainer_email='maintainers@vehicle-sim.example.com',
    description='Live ROS 2 vehicle-dynamics simulation with brush / Magic Formula tyres.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'vehicle-sim = vehicle_sim.cli.entry:main',
            'chassis = vehicle_sim.nodes.chassis:main',
            'tyre = vehicle_sim.nodes.tyre:main',
            'player = scenario_player.player_node:main',
            'recorder = vehicle_sim.recorder.node:main',
            'path_follower = vehicle_sim.nodes.controller:path_follower_main',
            'preview_driver = vehicle_sim.nodes.controller:preview_driver_main',
            'speed_controller = vehicle_sim.nodes.controller:speed_controller_main',
            'joy_teleop = vehicle_sim.nodes.joy_teleop:main',
            'cmd_vel = vehicle_sim.nodes.cmd_vel:main',
            'foxglove_bridge = vehicle_sim.foxglove_bridge.node:main',
        ],
    },
)
