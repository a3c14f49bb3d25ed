"""hand_sim: the plant node under the hand's name (config/hand_sim.yaml; the hand in
MuJoCo by default): `vsa_ros.nodes.plant`."""

from vsa_ros.nodes._ros import main_for
from vsa_ros.nodes.plant import HandSimNode

__all__ = ['HandSimNode', 'main']


def main() -> None:
    main_for(HandSimNode)


if __name__ == '__main__':
    main()
