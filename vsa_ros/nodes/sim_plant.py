"""sim_plant: the plant node under the single joint's name (config/sim.yaml; the single
joint on its own physics by default): `vsa_ros.nodes.plant`."""

from vsa_ros.nodes._ros import main_for
from vsa_ros.nodes.plant import SimPlantNode

__all__ = ['SimPlantNode', 'main']


def main() -> None:
    main_for(SimPlantNode)


if __name__ == '__main__':
    main()
