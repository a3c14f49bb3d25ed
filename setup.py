"""ament_python package vsa_ros (also installable with pip into a venv prefix)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'vsa_ros'
NODES = sorted(glob('resource/nodes/*'))

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, f'{PACKAGE}.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/config/presets', glob('config/presets/*.yaml')),
        (f'share/{PACKAGE}/config/devices', glob('config/devices/*.yaml')),
        (f'share/{PACKAGE}/config/foxglove', glob('config/foxglove/*.json')),
        (f'share/{PACKAGE}/config/dds', glob('config/dds/*.xml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.py')),
        (f'share/{PACKAGE}/msg_docs', glob('msg_docs/*.md')),
        # One executable per node where ros2cli looks for them (ros2 run vsa_ros <node>).
        (f'lib/{PACKAGE}', NODES),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='vsa_ros developers',
    maintainer_email='vsa_ros@example.com',
    description='ROS 2 software for an antagonistic cable-driven variable stiffness actuator',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'vsa-design = vsa_ros.nodes.entry:design',
            'vsa-bringup = vsa_ros.nodes.entry:bringup',
            'vsa-demo = vsa_ros.nodes.entry:demo',
            'vsa-bag = vsa_ros.nodes.entry:bag',
            'vsa-experiment = vsa_ros.nodes.entry:experiment',
            'vsa-analyze = vsa_ros.nodes.entry:analyze',
            'vsa-zero = vsa_ros.nodes.entry:zero',
            'vsa-ctl = vsa_ros.nodes.entry:ctl',
            'vsa-calibrate = vsa_ros.nodes.entry:calibrate',
            'vsa-commission = vsa_ros.nodes.entry:commission',
        ],
        # python-can's interface to the CAN emulator's process (vsa_ros.epos4.socket_bus).
        'can.interface': ['vsa_socket = vsa_ros.epos4.socket_bus:SocketBus'],
    },
)
