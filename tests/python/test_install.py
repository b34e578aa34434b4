"""`cmake --install` puts the ban package where the Python finds it for the prefix, and the
installed module works on its own (libban through its RPATH, the shipped models from
<prefix>/share/ban)."""

import os
import subprocess
import sys



def test_installed_package_imports_and_recovers(tmp_path, cmu_clip):
    build = os.environ.get("BAN_BINARY_DIR")
    rel = os.environ.get("BAN_PYTHON_INSTALL_DIR")
    assert build and rel, "ctest sets BAN_BINARY_DIR and BAN_PYTHON_INSTALL_DIR"
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    package = prefix / rel / "ban"
    assert (package / "__init__.py").is_file()
    assert list(package.glob("_core*.so"))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BAN_MODEL", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(prefix / rel)
    code = ("import ban, numpy as np\n"
            "print(ban.__version__)\n"
            "print(ban.__file__)\n"
            "p = np.random.default_rng(1).normal(size=(40, 31, 3)); p[10:14, 3] = np.nan\n"
            "names = ban.read(%r, asf=%r).joints\n"
            "r = ban.recover(ban.Motion(p, names, 120.0), method='ban')\n"
            "print(r.method, r.motion.missing)\n")
    script = code % (str(cmu_clip[0]), str(cmu_clip[1]))
    out = subprocess.run([sys.executable, "-c", script], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    version, path, result = out.stdout.strip().splitlines()
    print(f"installed: ban {version} from {path}; recover: {result}")
    assert version == os.environ["BAN_EXPECTED_VERSION"]
    assert path.startswith(str(prefix))
    assert result == "ban 0"
