from setuptools import find_packages, setup

package_name = 'auv_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['fastdds_profile.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    extras_require={'test': ['pytest', 'ruff']},
    maintainer='AUV FSMC maintainers',
    maintainer_email='maintainers@auv-fsmc.invalid',
    description='Shared parameter schema, vehicle types and ROS topic mapping.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
