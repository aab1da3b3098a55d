from setuptools import find_packages, setup

package_name = 'auv_los_guidance'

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
    description='LOS guidance node: virtual target, errors, nu_LOS, q_d, u_d (eqs. 9-20).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'los_guidance_node = auv_los_guidance.los_guidance_node:main',
        ],
    },
)
