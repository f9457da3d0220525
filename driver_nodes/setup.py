from setuptools import find_packages, setup

package_name = "driver_nodes"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*", "tests", "tests.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="vehicle_sim maintainers",
    maintainer_email="vehicle-sim-maintainers@example.com",
    description="Driver nodes publishing vehicle_sim_msgs/DriverCommand.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "smoke_publisher = driver_nodes.smoke_publisher:main",
            "driver_node = driver_nodes.driver_node:main",
            "task_follower = driver_nodes.task_follower:main",
        ],
    },
)
