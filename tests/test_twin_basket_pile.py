"""Pass-to-M onto a pile of tools higher than the basket's walls, in real physics (issue 5).

Abstract baskets have no capacity, so a policy may pass one TurtleBot tool after tool.  The team counted a
tool as in a basket only up to 15 cm above its floor: a pile of seven tools reaches higher, and a pass whose
tool came to rest on top of it ended FAILED ("not in turtlebot_1's basket") although the tool lay there.
"""

import numpy as np

import twin
from twin.core import RUNNING, SUCCEEDED

OLD_WINDOW = 0.15  # m above the basket floor: where the team used to stop looking


def lying_in(bot, point) -> bool:
    """Inside the basket walls' footprint, above its floor, at any height."""
    pos, rot = bot.basket_frame()
    x, y, z = rot.T @ (np.asarray(point) - pos)
    return bool(abs(x) <= bot.basket_half[0] and abs(y) <= bot.basket_half[1] and z >= -0.01)


def test_a_tool_passed_onto_a_tall_pile_is_in_the_basket():
    env = twin.make("warehouse-c", fidelity="physics", horizon=200)
    d = env.domain
    receiver = 1
    # how high eight tools pile is chaotic in the seed: after the supply stacks were settled without gaps and the
    # tape measures stacked on their mesh copies (benchmarks/RESULTS.md, "sixth pass") seeds 0 and 2 pile 13.4 and
    # 13.2 cm high, below the old window, so they test nothing; seeds 1 and 3 pile 23.1 and 20.1 cm
    decision = env.reset_decision(seed=1)
    order = [0, 1, 2] * 3  # every tool, one type after another, to TurtleBot 1; TurtleBot 0 waits in the tool room
    heights, tool = [], None
    while not decision.done and len(heights) < 8:
        actions = [d.go_tr] * d.n_tbs + [0]
        actions[receiver] = d.go_tool
        if decision.ready[d.fetch]:
            if not d.staged and order:
                actions[d.fetch] = d.search_offset + order.pop(0)
            elif d.staged and d._waiting(receiver):
                actions[d.fetch] = d.pass_offset + receiver
                tool = d.team.staged[0][0]
        decision = env.step_decision(actions)
        if decision.ready[d.fetch] and decision.status[d.fetch] != RUNNING and tool is not None:
            bot, p = d.team.bots[receiver], d.arena.data.xpos[tool.body]
            assert (decision.status[d.fetch] == SUCCEEDED) == lying_in(bot, p), d.team.reason(d.fetch)
            assert (tool in d.team.tools_in(bot)) == lying_in(bot, p)
            heights.append(p[2] - bot.basket_frame()[0][2])
            tool = None
    assert len(heights) == 8 and max(heights) > OLD_WINDOW  # the pile rose above the old window
