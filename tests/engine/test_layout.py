"""The house's rules, read off the code: the engine (python/orchestrator) names nothing of the
robot and imports nothing of it; no module imports itself back through others; no Python
module is over 500 lines; one step loop in production."""
import ast
import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "python" / "orchestrator"
ROBOT = ROOT / "python" / "wriggle"

# what only the robot side may name: its instances, its variables and modes, its experiments
ROBOT_WORDS = re.compile(r"rigid_body|controller|wing_aero|sensors|wriggle_|heading|yaw|roll|pitch|flight|"
                         r"kinematics|wingbeat|HEADING_MODE|RigidBody|FlightController|WingAero")


def modules(folder):
    return sorted(p for p in folder.rglob("*.py") if "__pycache__" not in p.parts)


def code_tokens(path):
    """The names and string literals of a module, without its docstrings and comments."""
    text = path.read_text()
    tree = ast.parse(text)
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                docstrings.add(body[0].lineno)
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.NAME or (tok.type == tokenize.STRING and tok.start[0] not in docstrings):
            out.append((tok.start[0], tok.string))
    return out


def test_the_engine_names_nothing_of_the_robot():
    found = [f"{p.relative_to(ROOT)}:{line}: {text}" for p in modules(ENGINE) for line, text in code_tokens(p)
             if ROBOT_WORDS.search(text)]
    native = [f"{p.relative_to(ROOT)}:{k}: {line.strip()}" for p in sorted((ENGINE / "native").glob("*.[ch]pp"))
              for k, line in enumerate(p.read_text().splitlines(), 1)
              if not line.lstrip().startswith("//") and ROBOT_WORDS.search(line.split("//")[0])]
    assert not found + native, "\n".join(found + native)


def imports(path, package, known=frozenset()):
    """The project's modules that ``path`` (a module of ``package``) imports, anywhere in it;
    ``from X import a`` where a is a module of ``known`` imports a, else X."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "wriggle"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "wriggle":
                continue
            subs = {f"{mod}.{a.name}" for a in node.names} & known
            out |= subs
            if len(subs) < len(node.names):  # names of the module itself (not submodules)
                out.add(mod)
    return out


def graph():
    """{module: the project's modules it imports}, for every module of the two packages."""
    names = {}
    for folder, package in ((ENGINE, "wriggle.orchestrator"), (ROBOT, "wriggle")):
        for p in modules(folder):
            rel = p.relative_to(folder).with_suffix("")
            parts = [x for x in rel.parts if x != "__init__"]
            if folder == ROBOT and parts[:1] == ["orchestrator"]:
                continue
            names[".".join([package] + parts)] = (p, package + ("." + ".".join(rel.parts[:-1]) if len(rel.parts) > 1
                                                                else ""))
    edges = {}
    for name, (path, pkg) in names.items():
        here = pkg if path.name != "__init__.py" else name
        edges[name] = {m for m in imports(path, here, set(names)) if m in names and m != name}
    return edges


def test_the_engine_imports_nothing_of_the_robot():
    edges = graph()
    bad = [f"{a} imports {b}" for a, bs in edges.items() if a.startswith("wriggle.orchestrator")
           for b in bs if not b.startswith("wriggle.orchestrator")]
    assert not bad, bad


def test_no_module_imports_itself_back_through_others():
    edges = graph()
    cycles = []

    def visit(n, path, state):
        state[n] = "active"
        for m in sorted(edges[n]):
            if state.get(m) == "active":
                cycles.append(" -> ".join(path[path.index(m):] + [m]))
            elif m not in state:
                visit(m, path + [m], state)
        state[n] = "done"

    state = {}
    for n in sorted(edges):
        if n not in state:
            visit(n, [n], state)
    assert not cycles, cycles


def test_no_python_module_is_over_500_lines():
    long = [f"{p.relative_to(ROOT)}: {len(p.read_text().splitlines())}" for folder in (ENGINE, ROBOT)
            for p in modules(folder) if len(p.read_text().splitlines()) > 500]
    assert not long, long


def test_one_step_loop_in_production():
    """The step loop is native/schedule.hpp; no other production file steps FMUs in a loop
    (the Python loop and the monolithic one are the tests' and the benchmark's oracles)."""
    steppers = []
    for p in modules(ENGINE) + modules(ROBOT):
        for loop in (n for n in ast.walk(ast.parse(p.read_text())) if isinstance(n, (ast.For, ast.While))):
            for call in (n for n in ast.walk(loop) if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)):
                if re.fullmatch(r"fmi[23]DoStep|doStep", call.func.attr):  # an FMU stepped in a loop
                    steppers.append(f"{p.relative_to(ROOT)}:{call.lineno}")
    assert not steppers, steppers
    loops = [p.name for p in (ENGINE / "native").glob("*.?pp") if "do_step(" in p.read_text()]
    # (model_exchange.hpp's do_step is one Model Exchange component's integration over a step,
    # which the loop calls in its place: it calls no DoStep)
    assert sorted(loops) == ["model_exchange.hpp", "schedule.hpp", "system_fmu.cpp"], loops
    assert "DoStep" not in (ENGINE / "native" / "model_exchange.hpp").read_text()
