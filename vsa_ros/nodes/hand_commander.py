"""hand_commander: the commander under the hand's name (config/hand_commander.yaml; the
hand by default)."""

from vsa_ros.nodes._ros import main_for
from vsa_ros.nodes.commander import HandCommanderNode

__all__ = ['HandCommanderNode', 'main']


def main() -> None:
    main_for(HandCommanderNode)


if __name__ == '__main__':
    main()
