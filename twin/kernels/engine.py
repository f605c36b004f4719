"""The macro-action books of B environments, as arrays (the kernels' MacroEngine).

These are :class:`twin.core.MacroEngine`'s quantities for environment ``b`` in
row ``b``, updated with the same floating-point operations in the same order,
so a kernel that drives them reproduces the Python engine bit for bit:
readiness, the ready agents' new macro-actions, and the span booking of the
per-agent (Mac-CERTs) and joint (Mac-JERTs) discounted rewards.  A domain
kernel's step loop is: :func:`begin` each agent (and start the ready ones'
macro-actions in the domain), tick until :func:`span_over`, then
:func:`close_span`.  That loop is written once, in :func:`reset` and
:func:`step`: a domain kernel module only registers its hooks (:func:`register`).
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
from numba import njit
from numba.core.errors import TypingError
from numba.extending import overload

from twin.core import NO_MACRO, RUNNING, SUCCEEDED

# The kernels never allocate arrays, so they run without numba's reference counting
# (``_nrt=False``): with it, every helper call that touches a state array does atomic
# increments and decrements, which made a Box Pushing decision ~100x slower.
entry_point = njit(cache=True, _nrt=False)
"""Compiles a kernel called from Python."""
helper = njit(cache=True, _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
"""Compiles a function only other kernels call: skipping its Python wrapper halves compile time."""


class Books(NamedTuple):
    t: np.ndarray                          # [B] ticks since reset
    done: np.ndarray                       # [B] terminated or truncated
    terminated: np.ndarray                 # [B]
    truncated: np.ndarray                  # [B]
    ready: np.ndarray                      # [B, n]
    macro: np.ndarray                      # [B, n] current macro-action (NO_MACRO after reset)
    status: np.ndarray                     # [B, n] the domain's status of it (twin.core codes)
    agent_reward: np.ndarray               # [B, n] r^c_i of the current / just-ended macro-action
    agent_discount: np.ndarray             # [B, n] gamma ** (ticks since it began)
    agent_duration: np.ndarray             # [B, n] tau_i
    joint_reward: np.ndarray               # [B] r^c since the previous decision point
    joint_duration: np.ndarray             # [B]
    reward: np.ndarray                     # [B] undiscounted team reward since then
    episode_return: np.ndarray             # [B]
    episode_discounted_return: np.ndarray  # [B]
    episode_discount: np.ndarray           # [B] gamma ** t


def new_books(num_envs: int, num_agents: int) -> Books:
    b, n = num_envs, num_agents
    return Books(
        t=np.zeros(b, np.int64),
        done=np.ones(b, np.bool_),
        terminated=np.zeros(b, np.bool_),
        truncated=np.zeros(b, np.bool_),
        ready=np.ones((b, n), np.bool_),
        macro=np.full((b, n), NO_MACRO, np.int64),
        status=np.full((b, n), SUCCEEDED, np.int64),
        agent_reward=np.zeros((b, n)),
        agent_discount=np.ones((b, n)),
        agent_duration=np.zeros((b, n), np.int64),
        joint_reward=np.zeros(b),
        joint_duration=np.zeros(b, np.int64),
        reward=np.zeros(b),
        episode_return=np.zeros(b),
        episode_discounted_return=np.zeros(b),
        episode_discount=np.ones(b),
    )


@helper
def reset_books(books: Books, b: int) -> None:
    """``MacroEngine.reset`` for environment b (before the domain's own reset)."""
    books.t[b] = 0
    books.done[b] = False
    books.terminated[b] = False
    books.truncated[b] = False
    for i in range(books.ready.shape[1]):
        books.ready[b, i] = True
        books.macro[b, i] = NO_MACRO
        books.status[b, i] = SUCCEEDED
        books.agent_reward[b, i] = 0.0
        books.agent_discount[b, i] = 1.0
        books.agent_duration[b, i] = 0
    books.joint_reward[b] = 0.0
    books.joint_duration[b] = 0
    books.reward[b] = 0.0
    books.episode_return[b] = 0.0
    books.episode_discounted_return[b] = 0.0
    books.episode_discount[b] = 1.0


@helper
def first_bad_action(books: Books, actions: np.ndarray, action_counts: np.ndarray) -> int:
    """``b * n + i`` of the first ready agent i of a live env b whose action is out of range, else -1."""
    n = actions.shape[1]
    for b in range(actions.shape[0]):
        if books.done[b]:
            continue
        for i in range(n):
            if books.ready[b, i] and not 0 <= actions[b, i] < action_counts[i]:
                return b * n + i
    return -1


@helper
def idle(books: Books, b: int) -> None:
    """A finished environment that is not reset: nothing happens, so its span is empty."""
    books.joint_reward[b] = 0.0
    books.joint_duration[b] = 0
    books.reward[b] = 0.0


@helper
def begin(books: Books, b: int, i: int, action: int) -> bool:
    """If agent i is ready, book its new macro-action and say so (the domain then starts it)."""
    if not books.ready[b, i]:
        return False
    books.macro[b, i] = action
    books.status[b, i] = RUNNING
    books.agent_reward[b, i] = 0.0
    books.agent_discount[b, i] = 1.0
    books.agent_duration[b, i] = 0
    return True


@helper
def span_over(books: Books, b: int, t: int, terminated: bool, horizon: int) -> bool:
    """Whether the span of ticks ends here: the task ended, the horizon, or a macro-action ended."""
    if terminated or t >= horizon:
        return True
    for i in range(books.status.shape[1]):
        if books.status[b, i] != RUNNING:
            return True
    return False


@helper
def close_span(
    books: Books, b: int, discounted: float, undiscounted: float, discount: float, t: int, terminated: bool,
    horizon: int,
) -> None:
    """Book a span of ticks ending at tick t (``MacroEngine._advance`` after its loop)."""
    span = t - books.t[b]
    books.episode_discounted_return[b] += books.episode_discount[b] * discounted
    books.episode_discount[b] *= discount
    books.episode_return[b] += undiscounted
    n = books.ready.shape[1]
    for i in range(n):
        books.agent_reward[b, i] += books.agent_discount[b, i] * discounted
        books.agent_discount[b, i] *= discount
        books.agent_duration[b, i] += span
    books.t[b] = t
    books.terminated[b] = terminated
    books.truncated[b] = not terminated and t >= horizon
    books.done[b] = books.terminated[b] or books.truncated[b]
    for i in range(n):
        books.ready[b, i] = books.done[b] or books.status[b, i] != RUNNING
    books.joint_reward[b] = discounted
    books.joint_duration[b] = span
    books.reward[b] = undiscounted


# -- the generic entry points -------------------------------------------------------------


class Hooks(NamedTuple):
    """A domain kernel's part of :func:`reset` and :func:`step` (``@helper`` kernels)."""

    reset_world: Callable  # (p, w, b): the domain's own reset of environment b
    start: Callable        # (p, w, b, i, action): agent i starts a new macro-action
    tick: Callable         # (p, w, status, b) -> (reward, terminated): one tick of environment b
    observe: Callable      # (p, w, b, i, out): agent i's observation into out
    write_state: Callable  # (p, w, status, b, out): the global state into out


_HOOKS: dict[type, Hooks] = {}


def register(params_class: type, hooks: Hooks) -> None:
    """Make :func:`reset` and :func:`step` drive the domain whose ``Params`` is ``params_class``.

    The hooks are looked up by the type of ``p`` when the entry points are
    compiled for it, so they are direct calls in the machine code (as fast as
    a hand-written loop) and the compiled entry points stay cacheable.
    """
    _HOOKS[params_class] = hooks


def _hook(p, name: str):
    hooks = _HOOKS.get(getattr(p, "instance_class", None))
    if hooks is None:
        raise TypingError(f"no domain kernel registered its hooks for params of type {p}")
    return getattr(hooks, name)


def _reset_world(p, w, b):
    """The registered domain's ``reset_world`` (resolved when compiled)."""


def _start(p, w, b, i, action):
    """The registered domain's ``start`` (resolved when compiled)."""


def _tick(p, w, status, b):
    """The registered domain's ``tick`` (resolved when compiled)."""


def _observe(p, w, b, i, out):
    """The registered domain's ``observe`` (resolved when compiled)."""


def _write_state(p, w, status, b, out):
    """The registered domain's ``write_state`` (resolved when compiled)."""


_HOOK_OPTIONS = {"_nrt": False, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}


@overload(_reset_world, jit_options=_HOOK_OPTIONS, inline="always")
def _reset_world_of(p, w, b):
    hook = _hook(p, "reset_world")
    return lambda p, w, b: hook(p, w, b)


@overload(_start, jit_options=_HOOK_OPTIONS, inline="always")
def _start_of(p, w, b, i, action):
    hook = _hook(p, "start")
    return lambda p, w, b, i, action: hook(p, w, b, i, action)


@overload(_tick, jit_options=_HOOK_OPTIONS, inline="always")
def _tick_of(p, w, status, b):
    hook = _hook(p, "tick")
    return lambda p, w, status, b: hook(p, w, status, b)


@overload(_observe, jit_options=_HOOK_OPTIONS, inline="always")
def _observe_of(p, w, b, i, out):
    hook = _hook(p, "observe")
    return lambda p, w, b, i, out: hook(p, w, b, i, out)


@overload(_write_state, jit_options=_HOOK_OPTIONS, inline="always")
def _write_state_of(p, w, status, b, out):
    hook = _hook(p, "write_state")
    return lambda p, w, status, b, out: hook(p, w, status, b, out)


@helper
def _reset_env(p, w, books: Books, obs: np.ndarray, state: np.ndarray, b: int) -> None:
    reset_books(books, b)
    _reset_world(p, w, b)
    for i in range(books.ready.shape[1]):
        _observe(p, w, b, i, obs[b, i])
    _write_state(p, w, books.status, b, state[b])


@entry_point
def reset(p, w, books: Books, obs: np.ndarray, state: np.ndarray, mask: np.ndarray) -> None:
    """Reset the environments where ``mask`` is set (continuing any random streams)."""
    for b in range(mask.shape[0]):
        if mask[b]:
            _reset_env(p, w, books, obs, state, b)


@entry_point
def step(
    p, w, books: Books, actions: np.ndarray, action_counts: np.ndarray, obs: np.ndarray, state: np.ndarray,
    auto_reset: bool,
) -> int:
    """Advance every environment to its next decision point (``MacroEngine.step``); -1.

    Environments that were already done are reset instead (continuing any
    random streams) when ``auto_reset`` is set, else left as they are
    (:func:`idle`).  If a ready agent's action is out of range nothing changes
    and the result is ``b * n + i`` (:func:`first_bad_action`)."""
    bad = first_bad_action(books, actions, action_counts)
    if bad >= 0:
        return bad
    n = books.ready.shape[1]
    for b in range(actions.shape[0]):
        if books.done[b]:
            if auto_reset:
                _reset_env(p, w, books, obs, state, b)
            else:
                idle(books, b)
            continue
        for i in range(n):
            if begin(books, b, i, actions[b, i]):
                _start(p, w, b, i, actions[b, i])
        t = books.t[b]
        discounted = undiscounted = 0.0
        discount = 1.0
        while True:
            reward, terminated = _tick(p, w, books.status, b)
            discounted += discount * reward
            discount *= p.gamma
            undiscounted += reward
            t += 1
            if span_over(books, b, t, terminated, p.horizon):
                break
        close_span(books, b, discounted, undiscounted, discount, t, terminated, p.horizon)
        for i in range(n):
            if books.ready[b, i]:
                _observe(p, w, b, i, obs[b, i])
        _write_state(p, w, books.status, b, state[b])
    return -1
