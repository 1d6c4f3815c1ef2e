"""The test session is strict (tests/conftest.py, pyproject's ``filterwarnings``): JAX
promotes no dtype and broadcasts no rank implicitly, and a warning is an error."""

import warnings

import jax
import jax.numpy as jnp
import pytest


def test_jax_promotes_no_dtype_implicitly():
    assert jax.config.jax_numpy_dtype_promotion == "strict"
    with pytest.raises(jax.dtypes.TypePromotionError):
        jnp.ones(2, dtype=jnp.float32) + jnp.ones(2, dtype=jnp.float64)


def test_jax_broadcasts_no_rank_implicitly():
    assert jax.config.jax_numpy_rank_promotion == "raise"
    with pytest.raises(ValueError, match="rank_promotion"):
        jnp.ones((2, 3)) + jnp.ones(3)
    # the explicit forms pass
    assert (jnp.ones((2, 3)) + jnp.ones(3)[None, :]).shape == (2, 3)
    assert (jnp.ones((2, 3)) + jnp.broadcast_to(jnp.ones(3), (2, 3))).shape == (2, 3)


def test_a_warning_is_an_error():
    with pytest.raises(UserWarning):
        warnings.warn("not silenced", UserWarning, stacklevel=1)


def test_a_compilation_cache_entry_read_while_written_is_only_compiled_again():
    """JAX's recovery from reading an entry another process is still writing (it warns and
    compiles the program itself) is the one UserWarning the session lets pass."""
    warnings.warn("Error reading persistent compilation cache entry for 'jit_stack': "
                  "ZstdError: error determining content size", UserWarning, stacklevel=1)  # fmt: skip
    with pytest.raises(UserWarning):
        warnings.warn("Error reading something else", UserWarning, stacklevel=1)
