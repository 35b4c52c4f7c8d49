"""Action interfaces: each one turns an agent's action into :class:`~soccer2d.controls.Controls`.

* :mod:`~soccer2d.actions.grf` — Google Research Football's 19 discrete actions;
* :mod:`~soccer2d.actions.commands` — the basic commands of robot-soccer simulators
  (dash, turn, kick, catch, move);
* :mod:`soccer2d.skills` — skills for layered learning (pass, shoot, dribble, ...).
"""
