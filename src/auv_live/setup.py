from setuptools import find_packages, setup

package_name = 'auv_live'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    extras_require={'test': ['pytest', 'ruff']},
    maintainer='AUV FSMC maintainers',
    maintainer_email='maintainers@auv-fsmc.invalid',
    description='Live Foxglove view of the AUV suite (WebSocket bridge) and its scene topics.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'live_bridge = auv_live.live_bridge:main',
            'scene_node = auv_live.scene_node:main',
        ],
    },
)
