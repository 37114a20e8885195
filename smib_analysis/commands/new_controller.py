"""``smib-analysis new-controller NAME``: write a commented template of a user controller that runs as is.

The template (:data:`TEMPLATE`) declares a :class:`~smib_analysis.controllers.declare.UserController`
that reproduces the paper's law (16) with other gains, its Lyapunov function V3 of (11) and the
claimed rate (17); it loads with ``--controller FILE:ClassName``, and ``python FILE`` makes the runs its
docstring names (:data:`RUNS`: Case 2 at the second printed ``T_r``, Case 1 at the first).

The file is new: an existing path (a file, a folder, a symlink, anything) is never overwritten, the
folder must exist and the name must end in ``.py``.  The text is written into a temporary file beside
it and linked to the name in one step, so a reader never sees half a file and a file created at the
same moment by someone else is not replaced.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile

from . import options as O

__all__ = ["register", "run", "DESCRIPTION", "RUNS", "TEMPLATE", "render", "class_name", "snake_name", "parse_name",
           "write_new_file"]

DESCRIPTION = """\
Write a commented template of your own controller into a new Python file: law (16) of the
paper with other gains (c1 = 5, c2 = c3 = 8), its Lyapunov function V3 and the claimed rate
(17).  It runs as is; edit the law, the gains, V and the texts, then use it on any command:

  smib-analysis simulate --controller FILE.py:ClassName
  smib-analysis report --controller FILE.py:ClassName --out /tmp/my-report

NAME is the controller's name (lower-case letters, digits, _; not a registry name), its class
name (MyLaw) or the new file's name (my_law.py, path/to/MyLaw.py); the others are derived:
my_law <-> class MyLaw <-> file my_law.py.  The file (default NAME.py) must not exist:
nothing is ever overwritten.  The declaration is described in docs/user_controllers.md.

With --system two-area the template is a law of Kundur's two-area system instead (an AVR + speed
stabiliser per machine and an SVC voltage regulator; gains per machine), used with --system two-area.

examples:
  smib-analysis new-controller my_law
  smib-analysis new-controller my_network_law --system two-area
  smib-analysis new-controller MyLaw
  smib-analysis new-controller controllers/my_law.py
  smib-analysis new-controller my_law --out controllers/my_law.py
"""
_CLASS_RE = re.compile(r"[A-Z][A-Za-z0-9]{0,39}\Z")

#: the runs of the template's ``python FILE``: (paper case, T_r reading), listed in its docstring
RUNS = (("2", "second"), ("1", "first"))

#: the template: ``{name}``, ``{cls}``, ``{file}``, ``{runs}`` (the words of :data:`RUNS`) and ``{runs_tuple}``
#: are filled in by :func:`render`
TEMPLATE = '''"""{cls}: the paper's law (16) with other gains -- a template of smib-analysis new-controller.

Use it on any command that takes --controller (the class is imported from this file and checked first):

    smib-analysis simulate --case 2 --controller {file}:{cls}
    smib-analysis simulate --case 1 --tr-reading first --controller {file}:{cls}
    smib-analysis report --controller {file}:{cls} --out /tmp/report-{name}

Run this file (python {file}) and it makes these runs, each of which completes:

{runs}

In Case 1 at the default T_r = 0.02 s under the "measured" model this law stops in network
resonance, as the paper's law (16) does (one of the package's findings: smib-analysis simulate
--case 1 --controller {file}:{cls} says so and which reading completes the run).

Everything below is plain SymPy: the law, V and the claimed rate are expressions of the states d.x,
the gains d.k.<name> and the plant parameters d.p.<name> (PlantParameters field names: M, D, P_m,
T_d0, T_r, V_inf, X_d, ...).  The package checks the declaration when the class is loaded (the law's
shape and symbols, that u(x_e) holds the plant at x_e, that V is positive definite near x_e); the
report (smib-analysis report --controller) studies it beside the paper's laws: symbolic checks of V
and dV/dt, linearisation, both cases under every reading, CCT, robustness, regions of attraction and
the claims "your controller vs the paper's".
"""

from smib_analysis.controllers.declare import UserController


class {cls}(UserController):
    """Law (16) of the paper: backstepping-like coordinated excitation and SVC control."""

    # --- who it is (name: lower-case identifier, not a registry name; label: legends and tables)
    name = "{name}"
    label = "{cls}: law (16), c1 = 5, c2 = c3 = 8"
    provenance = "template of smib-analysis new-controller: the paper's law (16) with other gains"

    # --- the states the law is written in: "paper" (x1 = delta - delta_e, x2 = omega - omega_s,
    # x3 = P_e, x4 = P_svc) returning [u_f/T'_0, u_r/T_r] (pu/s); or "physical" (delta, omega, E,
    # B_L) returning [u_f, u_r] (pu).  Either way the ABSOLUTE input, not a deviation from x_e's.
    states = "paper"

    # --- the gains and their default values (positive; 1/s here).  --gain c1=4 changes one.
    gains = {{"c1": 5.0, "c2": 8.0, "c3": 8.0}}

    def pq(self, d):
        """(P, Q) of (12) (rad/s^2)."""
        x1, x2, x3, x4 = d.x
        k, p = d.k, d.p
        common = (k.c1 + 1) * x1 / 2 + (k.c1 + 1 - p.D / p.M) * x2 / 2
        return common + (p.P_m - x3) / p.M, common - x4 / p.M

    def feedback(self, d):
        """The law (16): [u_f/T'_0, u_r/T_r] (pu/s) from f, g of (3) (d.f, d.g: the model it is designed on)."""
        x1, x2, x3, x4 = d.x
        k, p = d.k, d.p
        P, Q = self.pq(d)
        x2_dot = (p.P_m - p.D * x2 - x3 - x4) / p.M                       # row 2 of (6)
        common = k.c1 * x1 + (k.c1 + 3) * x2 / 2 + (k.c1 + 1 - p.D / p.M) * x2_dot / 2
        P_t, Q_t = k.c2 * P + common, k.c3 * Q + common                    # P~, Q~ of (14)
        v1 = (-d.f[2] + p.M * P_t) / d.g[2, 0]                             # u_f / T'_0
        v2 = (-d.f[3] - d.g[3, 0] * v1 + p.M * Q_t) / d.g[3, 1]            # u_r / T_r
        return [v1, v2]

    def lyapunov_candidate(self, d):
        """V3 of (11), or return None to declare no candidate."""
        x1, x2, x3, x4 = d.x
        P, Q = self.pq(d)
        return (x1 ** 2 + (d.k.c1 * x1 + x2) ** 2 + P ** 2 + Q ** 2) / 2

    def rate_claim(self, d):
        """The dV/dt the design claims, (17) (optional: delete this method if you claim none)."""
        x1, x2, x3, x4 = d.x
        k = d.k
        P, Q = self.pq(d)
        return -k.c1 * x1 ** 2 - (k.c1 * x1 + x2) ** 2 - k.c2 * P ** 2 - k.c3 * Q ** 2


if __name__ == "__main__":
    from smib_analysis import LoopSpec, get_case, simulate

    ctrl = {cls}()
    print(ctrl)
    # the runs the docstring names: (case, T_r reading); Case 1 at the default reading "second" (T_r = 0.02 s)
    # stops in network resonance, at "first" (T_r = 0.2 s) it completes
    for case, reading in {runs_tuple}:
        loop = LoopSpec(ctrl, tr_reading=reading).build()
        result = simulate(get_case(case), loop)
        print(f"Case {{case}} (T_r reading {{reading}}): {{result.status}} ({{result.message}}); "
              f"max delta {{result.delta.max():.4f}} rad")
'''

#: the template of ``new-controller NAME --system two-area``: a per-machine AVR with a speed stabiliser and an
#: SVC voltage regulator declared for the two-area system; ``{name}``, ``{cls}``, ``{file}`` filled by :func:`render`
TEMPLATE_TWO_AREA = '''"""{cls}: an AVR + speed stabiliser per machine and an SVC voltage regulator on Kundur's two-area system.

A template of smib-analysis new-controller --system two-area.  Use it with --system two-area:

    smib-analysis linear --system two-area --controller {file}:{cls}
    smib-analysis simulate --system two-area --event tie-fault --controller {file}:{cls}
    smib-analysis cct --system two-area --controller {file}:{cls}

Run this file (python {file}) and it prints the closed loop's inter-area mode.

The law is the ABSOLUTE input of every machine and of the SVC, [u_f1, ..., u_f4, u_r] (pu), as SymPy
expressions of: the states d.delta, d.omega, d.E (tuples, one per machine; rad, rad/s, pu) and d.B_L (pu);
the measured signals d.P_E, d.I_d, d.V_t (per machine, pu) and d.V_s (the SVC bus's |V|, pu); the law's
parameters d.p.M, d.p.D, d.p.T0, d.p.X_d, d.p.X_dp, d.p.r_a (per machine), d.p.omega_s, d.p.B_C, d.p.B_L0,
d.p.T_r; the equilibrium d.u_fe, d.V_te, d.delta_e, d.E_e, d.P_m (per machine), d.V_se; its own network
model d.model_P_E, d.model_I_d; and the gains d.k.<name>, each a tuple of one symbol per machine.  The
package checks the law when it is made for the system (its count, its symbols, that u(x_e) = u_e).
With svc_input = False the law returns [u_f1, ..., u_f4] only and also runs with --svc-bus none.
"""

from smib_analysis.controllers.declare import UserController


class {cls}(UserController):
    """Static exciter + speed stabiliser per machine, proportional SVC voltage regulator."""

    system = "two-area"    # the system the law is declared for (the default, "smib", is the paper's)
    name = "{name}"
    label = "{cls}: AVR + speed stabiliser, SVC regulator"
    provenance = "template of smib-analysis new-controller --system two-area: AVR, speed stabiliser, SVC regulator"

    # --- gains: one per machine (a number: the same default for every machine; or a tuple of 4 values)
    gains = {{"K_A": 20.0, "K_S": 2.0, "K_V": 5.0}}
    gain_units = {{"K_A": "pu/pu", "K_S": "pu s/rad", "K_V": "pu/pu"}}
    svc_input = True       # the law sets the SVC's u_r (False: field voltages only)

    def feedback(self, d):
        k = d.k
        u_f = [d.u_fe[i] + k.K_A[i] * (d.V_te[i] - d.V_t[i]) + k.K_S[i] * (d.omega[i] - d.p.omega_s)
               for i in range(d.n)]
        u_r = k.K_V[0] * (d.V_se - d.V_s)  # the SVC uses machine 1's entry of its per-machine gain
        return u_f + [u_r]


if __name__ == "__main__":
    from smib_analysis.systems.two_area import TwoAreaSystem
    from smib_analysis.systems.two_area_study import inter_area, modes_of
    from smib_analysis.systems.two_area_user import UserNetworkLaw

    system = TwoAreaSystem()
    ia = inter_area(modes_of(UserNetworkLaw(system, {cls}).jacobian(), system))
    print(f"{cls}: inter-area mode {{ia.eigenvalue:.4f}} 1/s, zeta {{ia.zeta:.4f}}")
'''


def class_name(name: str) -> str:
    """``my_law`` -> ``MyLaw`` (a letter is prepended when the result would not start with one)."""
    out = "".join(part[:1].upper() + part[1:] for part in name.split("_") if part)
    return out if out[:1].isalpha() else "C" + out


def snake_name(cls: str) -> str:
    """``MyLaw`` -> ``my_law``, ``PIDLaw`` -> ``pid_law`` (the controller name of a class name)."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", cls).lower()


def parse_name(text: str) -> tuple:
    """``(name, class name, file or None)`` of new-controller's NAME: a name, a class name or a file name.

    ``my_law`` -> ``("my_law", "MyLaw", None)``; ``MyLaw`` -> ``("my_law", "MyLaw", None)``;
    ``dir/my_law.py`` -> ``("my_law", "MyLaw", "dir/my_law.py")``.  The name is checked by :func:`render`.
    """
    file = None
    base = text
    if isinstance(text, str) and text.endswith(".py"):
        file, base = text, os.path.basename(text)[:-3]
    if isinstance(base, str) and _CLASS_RE.match(base):
        return snake_name(base), base, file
    return base, class_name(base) if isinstance(base, str) else base, file


def render(name: str, file: str, cls: str | None = None, system: str | None = None) -> str:
    """The template for the controller ``name`` (class ``cls``, default :func:`class_name`) in ``file``, for
    ``system`` (default the SMIB: :data:`TEMPLATE`; ``"two-area"``: :data:`TEMPLATE_TWO_AREA`).

    The name is checked first.
    """
    from ..controllers.declare import NAME_RE
    from ..controllers import REGISTRY
    from ..errors import SmibInputError
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise SmibInputError("NAME", name, "a name of lower-case letters, digits and _, starting with a letter "
                                           "(at most 40 characters)")
    if name in REGISTRY or name == "open_loop":
        raise SmibInputError("NAME", name, "a name that is not a registry controller or 'open_loop'")
    from ..systems import DEFAULT_SYSTEM, check_system
    if system is not None and check_system(system).name != DEFAULT_SYSTEM:
        return TEMPLATE_TWO_AREA.format(name=name, cls=cls or class_name(name), file=file)
    from ..parameters import TR_READINGS
    runs = "\n".join(f"    Case {c} at T_r = {TR_READINGS[r]:g} s (the {r} printed reading)" for c, r in RUNS)
    return TEMPLATE.format(name=name, cls=cls or class_name(name), file=file, runs=runs, runs_tuple=repr(RUNS))


def write_new_file(path, text: str, what: str = "--out") -> str:
    """Write ``text`` into the new file ``path`` (module docstring); returns the path.

    ``what`` names the path in the errors: the option the user gave (``--out``) or where the default
    came from (``"the file (default NAME.py)"``).

    Raises
    ------
    SmibInputError
        For an existing path (never overwritten), a missing folder, a name not ending in ``.py``.
    """
    from ..errors import SmibInputError
    p = os.fsdecode(os.fspath(path))
    if not p or "\0" in p:
        raise SmibInputError(what, p, "a file name ending in .py")
    if not p.endswith(".py"):
        raise SmibInputError(what, p, "a file name ending in .py (it is imported as Python)")
    if os.path.lexists(p):
        kind = "folder" if os.path.isdir(p) else "file"
        raise SmibInputError(what, p, f"a new file (a {kind} of that name exists; it is never overwritten)")
    folder = os.path.dirname(os.path.abspath(p))
    if not os.path.isdir(folder):
        raise SmibInputError(what, p, "a file in an existing folder")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(p)}.tmp-", dir=folder)
    except OSError as exc:
        raise SmibInputError(what, p, f"a file in a writable folder ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        try:
            os.link(tmp, p)  # fails if the name appeared meanwhile: never replaces
        except FileExistsError:
            raise SmibInputError(what, p, "a new file (it was created meanwhile; it is not overwritten)") from None
        except OSError:  # a file system without hard links: exclusive creation instead
            try:
                fd2 = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                raise SmibInputError(what, p, "a new file (it exists; it is not overwritten)") from None
            with os.fdopen(fd2, "w", encoding="utf-8", newline="") as fh:
                fh.write(text)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
    return p


def register(subparsers) -> None:
    """Add the ``new-controller`` sub-command."""
    p = subparsers.add_parser("new-controller", aliases=["new_controller"],
                              help="write a template of your own controller (law (16), other gains) into a new file",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("name", metavar="NAME", nargs="?", default=None,
                   help="the controller's name (my_law: lower-case letters, digits, _), its class name (MyLaw) "
                        "or the new file (my_law.py); required")
    p.add_argument("--out", metavar="FILE.py", default=None, help="the new file (default: NAME.py here; never "
                                                                  "overwritten)")
    p.add_argument("--system", default=O.SYSTEM_NAMES[0], choices=O.SYSTEM_NAMES,
                   help=f"the system the law is declared for: {O.SYSTEM_NAMES[0]} (default: law (16) with other "
                        f"gains) or {O.SYSTEM_NAMES[1]} (an AVR + speed stabiliser per machine and an SVC regulator)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Write the template; prints the file and how to use it; returns 0."""
    from ..errors import SmibInputError
    if args.name is None:
        raise SmibInputError("NAME", None, "a controller name, e.g. smib-analysis new-controller my_law")
    name, cls, file = parse_name(args.name)
    if file is not None and args.out is not None:
        raise SmibInputError("--out", args.out, f"no --out when NAME is a file name ({args.name!r}): give one of "
                                                "them")
    if args.out is not None:
        out, what = args.out, "--out"
    elif file is not None:
        out, what = file, "NAME"
    else:
        out, what = f"{name}.py", f"the default file {name}.py (from NAME; --out chooses another)"
    text = render(name, out, cls, args.system)
    write_new_file(out, text, what)
    if args.system != O.SYSTEM_NAMES[0]:
        print(f"wrote {out} (class {cls}: an AVR + speed stabiliser per machine, an SVC regulator); use it with\n"
              f"  smib-analysis linear --system {args.system} --controller {out}:{cls}\n"
              f"  smib-analysis simulate --system {args.system} --controller {out}:{cls}")
        return 0
    print(f"wrote {out} (class {cls}: law (16) with c1 = 5, c2 = c3 = 8); use it with\n"
          f"  smib-analysis simulate --controller {out}:{cls}\n"
          f"  smib-analysis report --controller {out}:{cls} --out /tmp/report-{name}")
    return 0
