from glob import glob

from setuptools import setup

package_name = 'auv_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=[],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    extras_require={'test': ['pytest', 'ruff']},
    maintainer='AUV FSMC maintainers',
    maintainer_email='maintainers@auv-fsmc.invalid',
    description='Scenario configuration (ROS 2 params files) for the AUV suite.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
