"""hand_pots: pot_sensor under the hand's name (config/hand_pots.yaml; the hand by default)."""

from vsa_ros.nodes._ros import main_for
from vsa_ros.nodes.pot_sensor import HandPotsNode

__all__ = ['HandPotsNode', 'main']


def main() -> None:
    main_for(HandPotsNode)


if __name__ == '__main__':
    main()
