#include "vtkMERayPythonLock.h"

#include <dlfcn.h>

namespace
{
// The C API functions this needs (stable since Python 3.4), from whatever Python the process
// runs; all null when it runs none.
struct PythonApi
{
  int (*IsInitialized)() = nullptr;
  int (*HoldsLock)() = nullptr;
  void* (*SaveThread)() = nullptr;
  void (*RestoreThread)(void*) = nullptr;

  PythonApi()
  {
    auto find = [](const char* name) { return dlsym(RTLD_DEFAULT, name); };
    this->IsInitialized = reinterpret_cast<int (*)()>(find("Py_IsInitialized"));
    this->HoldsLock = reinterpret_cast<int (*)()>(find("PyGILState_Check"));
    this->SaveThread = reinterpret_cast<void* (*)()>(find("PyEval_SaveThread"));
    this->RestoreThread = reinterpret_cast<void (*)(void*)>(find("PyEval_RestoreThread"));
    if (!this->IsInitialized || !this->HoldsLock || !this->SaveThread || !this->RestoreThread)
    {
      this->IsInitialized = nullptr;
    }
  }
};

const PythonApi& Api()
{
  static const PythonApi api;
  return api;
}

// The thread state this thread gave up in its innermost Released scope (null: none).
thread_local void* ReleasedState = nullptr;
} // namespace

//------------------------------------------------------------------------------
vtkMERayPythonLock::Released::Released()
{
  const PythonApi& api = Api();
  if (api.IsInitialized && api.IsInitialized() && api.HoldsLock())
  {
    this->Outer = ReleasedState;
    this->State = api.SaveThread();
    ReleasedState = this->State;
  }
}

vtkMERayPythonLock::Released::~Released()
{
  if (this->State)
  {
    ReleasedState = this->Outer;
    Api().RestoreThread(this->State);
  }
}

//------------------------------------------------------------------------------
vtkMERayPythonLock::Taken::Taken()
{
  if (ReleasedState)
  {
    this->State = ReleasedState;
    ReleasedState = nullptr;
    Api().RestoreThread(this->State);
  }
}

vtkMERayPythonLock::Taken::~Taken()
{
  if (this->State)
  {
    Api().SaveThread();
    ReleasedState = this->State;
  }
}
