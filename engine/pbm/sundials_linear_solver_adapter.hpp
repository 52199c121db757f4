#pragma once
// The SUNLinearSolver boilerplate shared by millkin's custom direct solvers: the ops table, the content the
// solver owns, and its free. A solver supplies only its Content (with a `last_flag` member) and its
// setup/solve (and, if it needs one, initialize) functions.
#include <new>
#include <utility>

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace millkin::pbm {

template <class Content>
Content& solver_content(SUNLinearSolver S) {
  return *static_cast<Content*>(S->content);
}

struct DirectSolverFunctions {
  int (*setup)(SUNLinearSolver, SUNMatrix);
  int (*solve)(SUNLinearSolver, SUNMatrix, N_Vector x, N_Vector b, sunrealtype tol);
  int (*initialize)(SUNLinearSolver) = [](SUNLinearSolver) { return int{SUNLS_SUCCESS}; };
};

// A SUNLINEARSOLVER_DIRECT / SUNLINEARSOLVER_CUSTOM solver owning `content`. Free with SUNLinSolFree;
// returns NULL when allocation fails.
template <class Content>
SUNLinearSolver make_direct_linear_solver(SUNContext context, const DirectSolverFunctions& f, Content content) {
  SUNLinearSolver S = SUNLinSolNewEmpty(context);
  if (!S) return nullptr;
  S->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  S->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  S->ops->initialize = f.initialize;
  S->ops->setup = f.setup;
  S->ops->solve = f.solve;
  S->ops->lastflag = [](SUNLinearSolver s) -> sunindextype { return solver_content<Content>(s).last_flag; };
  S->ops->free = [](SUNLinearSolver s) -> int {
    if (!s) return SUNLS_SUCCESS;
    delete static_cast<Content*>(s->content);
    s->content = nullptr;
    SUNLinSolFreeEmpty(s);
    return SUNLS_SUCCESS;
  };
  S->content = new (std::nothrow) Content(std::move(content));
  if (!S->content) {
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  return S;
}

}  // namespace millkin::pbm
