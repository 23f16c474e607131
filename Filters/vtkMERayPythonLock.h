/**
 * @class   vtkMERayPythonLock
 * @brief   Lets other Python threads run while a vtkMERayVolumeMapper casts rays.
 *
 * VTK 9.1's wrapping holds Python's global interpreter lock through every wrapped call, so a
 * render in one Python thread stopped every other (a GUI's, a server's, a second render), and
 * has no hint to release it. The mapper releases it itself around the work that touches no
 * Python object: the topology build and the ray casting. The few Python functions it needs are
 * looked up in the running process, so the module does not link Python: in a C++ program, or
 * on a thread that does not hold the lock, a Released scope does nothing. Other threads may
 * then run Python, not change what the render reads (the input's arrays, the mapper).
 *
 * A plain C++ class, not wrapped: vtkMERayVolumeMapper's private helper.
 *
 * @sa vtkMERayVolumeMapper
 */
#ifndef vtkMERayPythonLock_h
#define vtkMERayPythonLock_h

class vtkMERayPythonLock
{
public:
  /// Releases the lock for its scope when this thread holds it.
  class Released
  {
  public:
    Released();
    ~Released();
    Released(const Released&) = delete;
    Released& operator=(const Released&) = delete;

  private:
    void* State = nullptr;
    void* Outer = nullptr;
  };

  /// Within a Released scope of this thread, takes the lock back for its own scope: for a call
  /// that may run Python (an observer of the mapper's progress). Elsewhere it does nothing.
  class Taken
  {
  public:
    Taken();
    ~Taken();
    Taken(const Taken&) = delete;
    Taken& operator=(const Taken&) = delete;

  private:
    void* State = nullptr;
  };
};

#endif
